#include "chute/pile_summary.hpp"

#include "chute/id_order_sum.hpp"

namespace chute {

PileSummary summarize(const Simulation& sim) {
  const Particles& p = sim.particles();
  PileSummary s;
  s.step = sim.step_count();
  s.time = sim.time();
  s.mobile_count = p.mobile_count();
  s.base_surface = sim.base_surface();
  const auto [vx, z] = sum_mobile_by_id<2>(p, [&](std::size_t i, double* out) {
    out[0] = p.velocity[i].x();
    out[1] = p.position[i].z();
  });
  set_from_sums(s, sim.energies(), vx, z);
  s.max_overlap_ratio = sim.last_contacts().max_overlap_ratio;
  s.contact_count = sim.last_contacts().contact_count;
  return s;
}

void set_from_sums(PileSummary& s, const Energies& e, double sum_velocity_x, double sum_z) {
  const auto n = static_cast<double>(s.mobile_count);
  s.translational_energy_per_particle = e.kinetic_translational / n;
  s.rotational_energy_per_particle = e.kinetic_rotational / n;
  s.kinetic_energy_per_particle = s.translational_energy_per_particle + s.rotational_energy_per_particle;
  s.potential_energy_per_particle = e.gravitational / n;
  s.elastic_energy_per_particle = e.elastic / n;
  s.mean_velocity_x = sum_velocity_x / n;
  s.height = 2.0 * (sum_z / n - s.base_surface);
}

}  // namespace chute
