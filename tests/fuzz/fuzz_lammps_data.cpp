// libFuzzer: a LAMMPS data file, read or refused with an InputError naming
// "<source> line <n>" (lammps_data.hpp).
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "chute/errors.hpp"
#include "chute_io/lammps_data.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    (void)chute_io::read_lammps_data(in, "fuzz");
  } catch (const chute::InputError&) {
  }
  return 0;
}
