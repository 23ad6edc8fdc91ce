#include "chute/pile_sample.hpp"

#include "chute/simulation.hpp"

namespace chute {

PileSample sample_pile(const Simulation& sim) {
  PileSample s;
  s.step = sim.step_count();
  s.time = sim.time();
  s.base_surface = sim.base_surface();
  s.box = sim.box();
  s.particles = sim.particles();
  s.index_by_id = s.particles.index_by_id();
  const NeighbourList& list = sim.neighbour_list();
  list.for_each_pair_by_ids(s.index_by_id, [&](std::size_t k) {
    if (!(list.result[k].overlap > 0.0)) return;  // apart: no force
    s.contacts.push_back({list.first[k], list.second[k], list.result[k].force_on_first});
  });
  return s;
}

}  // namespace chute
