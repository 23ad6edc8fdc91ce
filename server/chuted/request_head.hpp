#pragma once
// The request_id of a request frame that cannot be read in full (larger
// than max-request-bytes, or not a chute.v1.Request), so that its refusal
// can still name it and the client match it: the frame's fields are walked
// from its head, without reading any field's contents, until field 1.
#include <cstddef>
#include <cstdint>
#include <optional>

namespace chute::server {

// Field 1 (request_id, a varint) of a serialised chute.v1.Request, where the
// bytes before it are well formed; nullopt where it is absent, damaged, or
// later than the first 64 fields. The frame is not parsed, and a field's
// contents are skipped by their length, not read.
std::optional<std::uint64_t> request_id_of(const void* frame, std::size_t size);

}  // namespace chute::server
