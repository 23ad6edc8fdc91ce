#include "chute/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "chute/energy_terms.hpp"
#include "chute/errors.hpp"
#include "chute/id_order_sum.hpp"
#include "chute/kernel_clones.hpp"
#include "chute/leapfrog.hpp"
#include "chute/rough_base.hpp"
#include "chute/tilt.hpp"

namespace chute {

namespace {

void check_particles(const Particles& p) {
  if (p.mobile_count() == 0) throw InputError("N", "the pile has no mobile particles (N must be > 0)");
  const std::size_t n = p.size();
  for (std::size_t size : {p.velocity.size(), p.angular_velocity.size(), p.force.size(), p.torque.size(),
                           p.diameter.size(), p.mass.size(), p.id.size(), p.image_x.size(), p.image_y.size()})
    if (size != n) throw InputError("particles", "particle arrays of different lengths");
  if (p.fixed_count > n) throw InputError("particles", "more fixed particles than particles");
  std::vector<bool> seen(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t id = p.id[i];
    if (id < 0 || static_cast<std::size_t>(id) >= n || seen[static_cast<std::size_t>(id)])
      throw InputError("id", "particle ids must be a permutation of 0.." + std::to_string(n - 1));
    seen[static_cast<std::size_t>(id)] = true;
    if (!(p.diameter[i] > 0.0) || !std::isfinite(p.diameter[i]))
      throw InputError("diameter",
                       "particle " + std::to_string(id) + " has diameter " + format_number(p.diameter[i]));
    if (!(p.mass[i] > 0.0) || !std::isfinite(p.mass[i]))
      throw InputError("mass", "particle " + std::to_string(id) + " has mass " + format_number(p.mass[i]));
    if (!p.position[i].allFinite() || !p.velocity[i].allFinite() || !p.angular_velocity[i].allFinite())
      throw InputError("position",
                       "particle " + std::to_string(id) + " has a non-finite position or velocity");
    if (!p.force[i].allFinite() || !p.torque[i].allFinite())
      throw InputError("force", "particle " + std::to_string(id) + " has a non-finite force or torque");
  }
}
// Histories from outside (a checkpoint, a caller) must name real pairs, in
// the order the neighbour list looks them up in.
void check_contacts(const std::vector<ContactHistory>& contacts, std::size_t n) {
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const ContactHistory& c = contacts[k];
    const bool in_range =
        c.id_first >= 0 && c.id_first < c.id_second && static_cast<std::size_t>(c.id_second) < n;
    if (!in_range)
      throw InputError("contacts", "contact " + std::to_string(k) + " names particles " +
                                       std::to_string(c.id_first) + " and " + std::to_string(c.id_second) +
                                       ": needs 0 <= first < second < " + std::to_string(n));
    if (k > 0 && !(contacts[k - 1].id_first < c.id_first ||
                   (contacts[k - 1].id_first == c.id_first && contacts[k - 1].id_second < c.id_second)))
      throw InputError("contacts", "contacts must be sorted by (first, second) without repeats; contact " +
                                       std::to_string(k) + " is not");
    if (!c.tangential_displacement.allFinite())
      throw InputError("contacts",
                       "contact " + std::to_string(k) + " has a non-finite tangential displacement");
  }
}

// The step's two passes over the particles, each over one thread's part
// [begin, end) of them, compiled once per instruction set (kernel_clones.hpp):
// generic x86-64 code does these 3-vector updates two doubles at a time.
// The first half kick and the drift, with the list's validity note; false
// if a particle went wild.
CHUTE_KERNEL_CLONES bool kick_and_drift_part(Particles& particles, const PeriodicBox& box,
                                             ListValidity& validity, int t, std::size_t begin,
                                             std::size_t end, double dt, const double* inverse_mass,
                                             const double* inverse_inertia, const Vec3& gravity) {
  bool all_sane = true;
  for (std::size_t i = begin; i < end; ++i)
    if (!kick_and_drift(particles, box, validity, t, i, dt, inverse_mass[i], inverse_inertia[i], gravity))
      all_sane = false;
  return all_sane;
}

// Each particle's sum of its contacts and its second half kick: a kick
// needs only its own particle's sum.
CHUTE_KERNEL_CLONES void sum_and_kick_part(Particles& particles, const NeighbourList& list, std::size_t begin,
                                           std::size_t end, double half_dt, const double* inverse_mass,
                                           const double* inverse_inertia, const Vec3& gravity) {
  for (std::size_t i = begin; i < end; ++i) {
    sum_contacts(particles, list, i);
    half_kick(particles, i, half_dt, inverse_mass[i], inverse_inertia[i], gravity);
  }
}

}  // namespace

Simulation::Simulation(Particles particles, PeriodicBox box, EngineParameters parameters, double tilt_deg,
                       const std::vector<ContactHistory>& contacts)
    : particles_(std::move(particles)),
      box_(box),
      parameters_(parameters),
      list_(parameters.skin, has_friction(parameters.contact)) {
  set_tilt_deg(tilt_deg);
  check_and_prepare(contacts);
  compute_forces(0.0);
}

Simulation::Simulation(SimulationState state, RestoreTag)
    : particles_(std::move(state.particles)),
      box_(state.box),
      parameters_(state.parameters),
      list_(state.parameters.skin, has_friction(state.parameters.contact)) {
  if (state.step < 0)
    throw InputError("step", "the step counter must be >= 0, got " + std::to_string(state.step));
  set_tilt_deg(state.tilt_deg);
  step_ = state.step;
  check_and_prepare(state.contacts);
}

Simulation Simulation::restore(SimulationState state) { return Simulation(std::move(state), RestoreTag{}); }

SimulationState Simulation::state() const {
  return SimulationState{particles_, box_, parameters_, tilt_deg_, step_, contacts()};
}

void Simulation::check_and_prepare(const std::vector<ContactHistory>& contacts) {
  if (!(box_.length_x > 0.0) || !std::isfinite(box_.length_x))
    throw InputError("length_x", "box length must be positive, got " + format_number(box_.length_x));
  if (!(box_.length_y > 0.0) || !std::isfinite(box_.length_y))
    throw InputError("length_y", "box length must be positive, got " + format_number(box_.length_y));
  check_particles(particles_);
  // The stiffest contact is between two of the smallest mobile spheres: one
  // with a fixed sphere of any size is slower (m_eff is the mobile one's mass,
  // twice as heavy, and d_eff at most twice as large), so the base's plate of
  // small spheres sets no limit.
  const auto first_mobile = particles_.diameter.begin() + static_cast<std::ptrdiff_t>(particles_.fixed_count);
  const double d_min = first_mobile != particles_.diameter.end()
                           ? *std::min_element(first_mobile, particles_.diameter.end())
                           : *std::min_element(particles_.diameter.begin(), particles_.diameter.end());
  validate(parameters_, d_min);
  CellGrid::check_box(box_, list_.cutoff(particles_));
  for (std::size_t i = 0; i < particles_.size(); ++i)
    box_.wrap(particles_.position[i], particles_.image_x[i], particles_.image_y[i]);
  check_contacts(contacts, particles_.size());
  base_surface_ = base_surface_height(particles_, box_);
  rebuild_neighbours(contacts);
}

void Simulation::set_tilt_deg(double tilt_deg) {
  require_tilt(tilt_deg);
  tilt_deg_ = tilt_deg;
  gravity_ = gravity_vector(parameters_.gravity, tilt_deg);
}

void Simulation::rebuild_neighbours(const std::vector<ContactHistory>& saved) {
  // Spatial sort of the mobile particles by cell: neighbours in space become
  // neighbours in memory. The base never moves and keeps its order.
  sort_grid_.bin(particles_, box_, list_.cutoff(particles_));
  std::vector<std::size_t> order(particles_.fixed_count);
  std::iota(order.begin(), order.end(), std::size_t{0});
  for (std::uint32_t i : sort_grid_.particles_by_cell())
    if (!particles_.is_fixed(i)) order.push_back(i);
  particles_.permute(order);
  inverse_mass_.resize(particles_.size());
  inverse_inertia_.resize(particles_.size());
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    inverse_mass_[i] = 1.0 / particles_.mass[i];
    inverse_inertia_[i] = 1.0 / particles_.moment_of_inertia(i);
  }
  list_.build(particles_, box_, saved);
  validity_.reset(particles_, box_, list_.cutoff(particles_) - list_.skin());
}

void Simulation::evaluate_contacts(double history_dt) {
  summary_ = evaluate_pairs(particles_, box_, list_, parameters_.contact, history_dt, &pair_split_);
  if (summary_.max_overlap_ratio > parameters_.max_overlap_fraction) {
    const std::size_t k = worst_overlap_pair(list_, particles_);
    const std::size_t i = particles_.is_fixed(list_.first[k]) ? list_.second[k] : list_.first[k];
    throw IntegrationError(step_, particles_.id[i],
                           "overlap " + format_number(summary_.max_overlap_ratio) +
                               " of the diameter exceeds max_overlap_fraction " +
                               format_number(parameters_.max_overlap_fraction) + " (time step too large?)");
  }
}

void Simulation::compute_forces(double history_dt) {
  evaluate_contacts(history_dt);
  gather_forces(particles_, list_);
}

void Simulation::step() {
  const double dt = parameters_.time_step;
  // First half kick and drift in one pass, which also takes each particle's
  // displacement for the list's validity test; a particle gone wild is not
  // wrapped (its image count would overflow) but reported below. Each
  // thread takes its part of the particles (work_split.hpp).
  bool all_sane = true;
  const std::size_t n = particles_.size();
  const std::size_t mobile_begin = particles_.fixed_count;
  const bool parallel = static_cast<std::ptrdiff_t>(n) > kParallelMinimum;
  int threads = 1;
  double busy = 0.0;
  const double step_start = wall_seconds();
  validity_.prepare(parallel ? max_thread_count() : 1);
#pragma omp parallel if (parallel) reduction(&& : all_sane) reduction(+ : busy)
  {
    const int t = thread_index();
    if (t == 0) threads = thread_count();
    const double start = wall_seconds();
    validity_.start(t);
    const WorkSplit::Part part = drift_split_.part(n - mobile_begin, t, thread_count());
    if (!kick_and_drift_part(particles_, box_, validity_, t, mobile_begin + part.begin,
                             mobile_begin + part.end, dt, inverse_mass_.data(), inverse_inertia_.data(),
                             gravity_))
      all_sane = false;
    const double end = wall_seconds();
    drift_split_.add_busy(t, end - start);
    busy += end - start;
  }
  ++step_;
  if (!all_sane) report_insane_particle();
  validity_.finish(threads);
  const bool rebuild = validity_.needs_rebuild(list_.skin());
  const double drift_end = wall_seconds();
  account_.busy[StepAccount::kick_drift] += busy;
  account_.wall[StepAccount::kick_drift] += drift_end - step_start;
  if (rebuild) {
    rebuild_neighbours(list_.contacts(particles_));
    ++account_.list_builds;
  }
  const double build_end = wall_seconds();
  account_.wall[StepAccount::list_build] += build_end - drift_end;
  account_.busy[StepAccount::list_build] += build_end - drift_end;
  evaluate_contacts(dt);
  const double pairs_end = wall_seconds();
  account_.wall[StepAccount::pair_loop] += pairs_end - build_end;
  account_.busy[StepAccount::pair_loop] += summary_.contact_part_busy + summary_.apart_part_busy;
  account_.contact_part_busy += summary_.contact_part_busy;
  account_.apart_part_busy += summary_.apart_part_busy;
  // Sums and second half kick in one pass: a particle's kick needs only its own sum.
  busy = 0.0;
#pragma omp parallel if (parallel) reduction(+ : busy)
  {
    const int t = thread_index();
    const double start = wall_seconds();
    const WorkSplit::Part part = sum_split_.part(n - mobile_begin, t, thread_count());
    sum_and_kick_part(particles_, list_, mobile_begin + part.begin, mobile_begin + part.end, 0.5 * dt,
                      inverse_mass_.data(), inverse_inertia_.data(), gravity_);
    const double end = wall_seconds();
    sum_split_.add_busy(t, end - start);
    busy += end - start;
  }
  drift_split_.rebalance(threads);
  pair_split_.rebalance(threads);
  sum_split_.rebalance(threads);
  account_.wall[StepAccount::sum_kick] += wall_seconds() - pairs_end;
  account_.busy[StepAccount::sum_kick] += busy;
  account_.threads = threads;
  ++account_.steps;
  account_.particle_steps += static_cast<std::int64_t>(n - mobile_begin);
  account_.contact_part_pairs += static_cast<std::int64_t>(summary_.contact_part_pairs);
  account_.apart_part_scanned += static_cast<std::int64_t>(summary_.apart_part_scanned);
  account_.apart_part_evaluated += static_cast<std::int64_t>(summary_.apart_part_evaluated);
  account_.touching_pairs += static_cast<std::int64_t>(summary_.contact_count);
}

void Simulation::run(std::int64_t steps) {
  for (std::int64_t s = 0; s < steps; ++s) step();
}

void Simulation::report_insane_particle() const {
  std::int32_t worst = -1;
  for (std::size_t i = particles_.fixed_count; i < particles_.size(); ++i)
    if (!within_reach(particles_, i) && (worst < 0 || particles_.id[i] < worst)) worst = particles_.id[i];
  throw IntegrationError(step_, worst, "position or velocity is not finite or beyond 1e9 d");
}

Energies Simulation::energies() const {
  // Sums in the order of the ids (id_order_sum.hpp), of the terms that a
  // run shared among processes sums too (energy_terms.hpp).
  const auto [translational, rotational, gravitational] = sum_mobile_by_id<3>(
      particles_,
      [&](std::size_t i, double* out) { particle_energy_terms(particles_, box_, gravity_, i, out); });
  Energies e;
  e.kinetic_translational = translational;
  e.kinetic_rotational = rotational;
  e.gravitational = gravitational;
  // The law's own energy, pair by pair in the order of the ids.
  with_law(parameters_.contact, [&](const auto& law) {
    e.elastic = sum_pairs_by_ids(list_, particles_.index_by_id(), [&](std::size_t k) {
      return pair_elastic_energy(law, particles_, box_, list_, k);
    });
  });
  return e;
}

std::size_t Simulation::memory_bytes() const {
  const Particles& p = particles_;
  const std::size_t per_vec = sizeof(Vec3);
  const std::size_t particle_bytes =
      (p.position.capacity() + p.velocity.capacity() + p.angular_velocity.capacity() + p.force.capacity() +
       p.torque.capacity()) *
          per_vec +
      (p.diameter.capacity() + p.mass.capacity()) * sizeof(double) +
      (p.id.capacity() + p.image_x.capacity() + p.image_y.capacity()) * sizeof(std::int32_t);
  const std::size_t inverse_bytes = (inverse_mass_.capacity() + inverse_inertia_.capacity()) * sizeof(double);
  return particle_bytes + inverse_bytes + sort_grid_.memory_bytes() + list_.memory_bytes() +
         validity_.memory_bytes();
}

}  // namespace chute
