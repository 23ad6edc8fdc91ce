#pragma once
// Large benchmark states for nothing: a flowing state repeated in the plane.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "chute/simulation.hpp"

namespace chute_bench {

// The state of `sim` repeated nx x ny times in the plane.
inline chute::Simulation tile(const chute::Simulation& sim, int nx, int ny) {
  const chute::Particles& p = sim.particles();
  const auto n = static_cast<std::int32_t>(p.size());
  const chute::PeriodicBox box{sim.box().length_x * nx, sim.box().length_y * ny};
  chute::Particles out;
  out.reserve(p.size() * static_cast<std::size_t>(nx * ny));
  std::vector<chute::ContactHistory> contacts;
  const std::vector<chute::ContactHistory> original = sim.contacts();
  for (int cy = 0; cy < ny; ++cy)
    for (int cx = 0; cx < nx; ++cx) {
      const std::int32_t offset = n * (cy * nx + cx);
      const chute::Vec3 shift(cx * sim.box().length_x, cy * sim.box().length_y, 0.0);
      for (std::size_t i = 0; i < p.size(); ++i)
        out.add(p.position[i] + shift, p.velocity[i], p.angular_velocity[i], p.diameter[i], p.mass[i],
                p.is_fixed(i), p.id[i] + offset);
      for (const chute::ContactHistory& c : original)
        contacts.push_back({c.id_first + offset, c.id_second + offset, c.tangential_displacement});
    }
  // A pair across the original periodic edge now joins neighbouring tiles:
  // its history stays with the copy in this tile and is simply not found
  // for that pair (it restarts from zero), which does not matter for timing.
  std::sort(contacts.begin(), contacts.end(), [](const auto& a, const auto& b) {
    return a.id_first != b.id_first ? a.id_first < b.id_first : a.id_second < b.id_second;
  });
  return chute::Simulation(std::move(out), box, sim.parameters(), sim.tilt_deg(), contacts);
}

}  // namespace chute_bench
