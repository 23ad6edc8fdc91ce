// libFuzzer: a checkpoint file, read or refused with chute_io's Error (or
// its FormatError).
#include <cstddef>
#include <cstdint>

#include "chute_io/checkpoint.hpp"
#include "chute_io/errors.hpp"
#include "fuzz_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = chute_fuzz::input_file(data, size, ".h5");
  try {
    (void)chute_io::read_checkpoint(path);
  } catch (const chute_io::Error&) {
  }
  return 0;
}
