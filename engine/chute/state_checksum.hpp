#pragma once
// A fingerprint of a simulation state: FNV-1a (64 bit) over the bytes of
// every particle's fields in id order, the contact histories, the box, the
// tilt and the step. The same state gives the same value whatever its
// storage order, so a run started from a saved state can name the state it
// came from, a replay can check it started from the same one, and the
// ranks of a run shared among processes can check they were given one.
#include <cstdint>
#include <string>

#include "chute/simulation.hpp"

namespace chute {

std::uint64_t state_checksum(const SimulationState& state);
// As 16 lowercase hex digits.
std::string state_checksum_hex(const SimulationState& state);

}  // namespace chute
