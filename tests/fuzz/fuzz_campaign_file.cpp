// libFuzzer: a campaign file, read or refused as bad usage (ClientError with
// kUsage, naming path:line). A refusal of another kind is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "chute_client/campaign_file.hpp"
#include "chute_client/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)chute::client::parse_campaign(std::string(reinterpret_cast<const char*>(data), size), "fuzz.toml");
  } catch (const chute::client::ClientError& e) {
    if (e.code() != chute::client::kUsage) std::abort();
  }
  return 0;
}
