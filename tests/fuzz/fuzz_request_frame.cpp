// libFuzzer: a request frame as the server reads it (parsed, then checked).
// A frame either parses or gets "does not parse"; a parsed one is accepted
// or refused with a RequestError. Anything else (a crash, another
// exception, a hang) is a finding.
#include <cstddef>
#include <cstdint>

#include "chute/v1/commands.pb.h"
#include "chute_scenefile/run_config.hpp"
#include "chuted/request_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  chute::v1::Request request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  chute::scenefile::RunConfig config;
  (void)chute::server::check_request(request, &config);
  return 0;
}
