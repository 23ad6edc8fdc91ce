// libFuzzer: a tilt protocol, read or refused with a ProtocolError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "chute_client/protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)chute::client::parse_protocol(std::string(reinterpret_cast<const char*>(data), size));
  } catch (const chute::client::ProtocolError&) {
  }
  return 0;
}
