// libFuzzer: an event log, read (a damaged tail is reported, never read
// past) or refused with an EventLogError.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "chute_eventlog/event_log.hpp"
#include "fuzz_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = chute_fuzz::input_file(data, size, ".log");
  try {
    const chute::eventlog::EventLog log = chute::eventlog::read_event_log(path);
    if (log.valid_bytes > log.file_bytes) std::abort();
  } catch (const chute::eventlog::EventLogError&) {
  }
  return 0;
}
