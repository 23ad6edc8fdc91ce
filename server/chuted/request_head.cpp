#include "chuted/request_head.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/wire_format_lite.h>

#include <climits>

namespace chute::server {

std::optional<std::uint64_t> request_id_of(const void* frame, std::size_t size) {
  using google::protobuf::internal::WireFormatLite;
  if (size > static_cast<std::size_t>(INT_MAX)) size = INT_MAX;  // the head is all that is read
  google::protobuf::io::CodedInputStream in(static_cast<const std::uint8_t*>(frame), static_cast<int>(size));
  constexpr int kMostFields = 64;
  for (int field = 0; field < kMostFields; ++field) {
    const std::uint32_t tag = in.ReadTag();
    if (tag == 0) return std::nullopt;  // the end, or not a tag
    if (WireFormatLite::GetTagFieldNumber(tag) == 1) {
      if (WireFormatLite::GetTagWireType(tag) != WireFormatLite::WIRETYPE_VARINT) return std::nullopt;
      std::uint64_t id = 0;
      if (!in.ReadVarint64(&id)) return std::nullopt;
      return id;
    }
    if (!WireFormatLite::SkipField(&in, tag)) return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace chute::server
