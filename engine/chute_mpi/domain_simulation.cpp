#include "chute_mpi/domain_simulation.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "chute/energy_terms.hpp"
#include "chute/errors.hpp"
#include "chute/leapfrog.hpp"
#include "chute/state_checksum.hpp"
#include "chute/tilt.hpp"
#include "chute/work_split.hpp"
#include "chute_mpi/exchange.hpp"
#include "chute_mpi/peer_failure.hpp"

namespace chute::mpi {

namespace {
constexpr int kGhostTag = 71;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

bool contains(const std::vector<int>& ranks, int rank) {
  return std::binary_search(ranks.begin(), ranks.end(), rank);
}

// Every rank must start from the same state (each builds or reads its own):
// with another, their ghosts and messages would not agree. The state's
// checksum and its time step, compared over the ranks; all of them refuse
// when either differs.
void require_the_same_state(MPI_Comm comm, const SimulationState& s) {
  const std::uint64_t checksum = state_checksum(s);
  const auto step = std::bit_cast<std::uint64_t>(s.parameters.time_step);
  // The lowest of each, and the complement of the highest.
  std::uint64_t range[4] = {checksum, ~checksum, step, ~step};
  MPI_Allreduce(MPI_IN_PLACE, range, 4, MPI_UINT64_T, MPI_MIN, comm);
  if (range[0] != ~range[1] || range[2] != ~range[3])
    throw InputError("state", "the ranks were given different states (each must build or read the same one)");
}

// The order of pairs by (id_first, id_second), for any record of a pair (records.hpp).
template <class PairRecord>
bool by_ids(const PairRecord& a, const PairRecord& b) {
  return a.id_first < b.id_first || (a.id_first == b.id_first && a.id_second < b.id_second);
}
}  // namespace

DomainSimulation::DomainSimulation(MPI_Comm comm, const SimulationState& state, const DomainGrid& grid)
    : comm_(comm),
      grid_(grid),
      box_(state.box),
      parameters_(state.parameters),
      list_(state.parameters.skin, has_friction(state.parameters.contact)) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &ranks_);
  if (grid_.ranks() != ranks_)
    throw InputError("ranks", std::to_string(ranks_) + " ranks cannot hold a grid of " +
                                  std::to_string(grid_.count_x()) + "x" + std::to_string(grid_.count_y()) +
                                  " domains (" + std::to_string(grid_.ranks()) + " ranks)");
  // Validated and put in shape (positions wrapped, histories of listed
  // pairs only) exactly as a run restored on one process.
  const Simulation restored = Simulation::restore(state);
  const SimulationState checked = restored.state();
  require_the_same_state(comm_, checked);
  base_surface_ = restored.base_surface();
  tilt_deg_ = checked.tilt_deg;
  gravity_ = gravity_vector(parameters_.gravity, tilt_deg_);
  step_ = checked.step;
  const Particles& p = checked.particles;
  run_particle_count_ = p.size();
  // As Simulation takes them: the list's cutoff, and the reach as the cutoff less the skin.
  halo_ = list_.cutoff(p);
  contact_reach_ = halo_ - list_.skin();
  std::vector<ParticleRecord> own, ghosts;
  std::vector<int> near;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const ParticleRecord record = record_of(p, i, p.id[i]);
    if (p.is_fixed(i)) {
      base_.push_back(record);
    } else if (grid_.owner(p.position[i]) == rank_) {
      own.push_back(record);
    } else {
      grid_.ranks_near(p.position[i], halo_, near);
      if (contains(near, rank_)) ghosts.push_back(record);
    }
  }
  std::vector<HistoryRecord> histories;
  histories.reserve(checked.contacts.size());
  for (const ContactHistory& c : checked.contacts) {
    HistoryRecord h{c.id_first, c.id_second, {}};
    copy_to(c.tangential_displacement, h.tangential_displacement);
    histories.push_back(h);
  }
  assemble(own, ghosts, std::move(histories));
}

void DomainSimulation::assemble(const std::vector<ParticleRecord>& own,
                                const std::vector<ParticleRecord>& ghosts,
                                std::vector<HistoryRecord> histories) {
  std::vector<int> near;
  std::vector<const ParticleRecord*> fixed;
  for (const ParticleRecord& b : base_) {
    grid_.ranks_near(vec(b.position), halo_, near);
    if (contains(near, rank_)) fixed.push_back(&b);
  }
  // Local ids in the order of the run's ids.
  run_id_.clear();
  for (const ParticleRecord* b : fixed) run_id_.push_back(b->id);
  for (const ParticleRecord& r : own) run_id_.push_back(r.id);
  for (const ParticleRecord& r : ghosts) run_id_.push_back(r.id);
  std::sort(run_id_.begin(), run_id_.end());
  auto local_id = [&](std::int32_t id) {
    return static_cast<std::int32_t>(std::lower_bound(run_id_.begin(), run_id_.end(), id) - run_id_.begin());
  };
  Particles p;
  p.reserve(run_id_.size());
  for (const ParticleRecord* b : fixed) add_record(p, *b, local_id(b->id));
  for (const ParticleRecord& r : own) add_record(p, r, local_id(r.id));
  for (const ParticleRecord& r : ghosts) add_record(p, r, local_id(r.id));
  const std::size_t own_end = p.fixed_count + own.size();
  // Neighbours in space become neighbours in memory: own particles by
  // cell, then the ghosts by cell (the base keeps its order).
  together(comm_, [&] { sort_grid_.bin(p, box_, halo_); });
  std::vector<std::size_t> order(p.fixed_count);
  std::iota(order.begin(), order.end(), std::size_t{0});
  for (std::uint32_t i : sort_grid_.particles_by_cell())
    if (!p.is_fixed(i) && i < own_end) order.push_back(i);
  for (std::uint32_t i : sort_grid_.particles_by_cell())
    if (i >= own_end) order.push_back(i);
  p.permute(order);
  local_ = std::move(p);
  own_end_ = own_end;
  owns_.assign(local_.size(), 0);
  for (std::size_t i = 0; i < local_.size(); ++i)
    owns_[i] = (i < local_.fixed_count ? grid_.owner(local_.position[i]) == rank_ : i < own_end_) ? 1 : 0;
  inverse_mass_.resize(local_.size());
  inverse_inertia_.resize(local_.size());
  for (std::size_t i = 0; i < local_.size(); ++i) {
    inverse_mass_[i] = 1.0 / local_.mass[i];
    inverse_inertia_[i] = 1.0 / local_.moment_of_inertia(i);
  }
  // The histories of pairs held here, by local ids, once each.
  std::sort(histories.begin(), histories.end(), by_ids<HistoryRecord>);
  std::vector<ContactHistory> saved;
  for (std::size_t k = 0; k < histories.size(); ++k) {
    const HistoryRecord& h = histories[k];
    if (k > 0 && !by_ids(histories[k - 1], h)) continue;  // a repeat from another rank: the same bits
    if (!std::binary_search(run_id_.begin(), run_id_.end(), h.id_first) ||
        !std::binary_search(run_id_.begin(), run_id_.end(), h.id_second))
      continue;
    saved.push_back({local_id(h.id_first), local_id(h.id_second), vec(h.tangential_displacement)});
  }
  together(comm_, [&] { list_.build(local_, box_, saved); });
  // The validity's layers over the run's height range.
  double range[2] = {kInfinity, kInfinity};  // lowest z, and the negative of the highest
  for (const Vec3& r : local_.position) {
    range[0] = std::min(range[0], r.z());
    range[1] = std::min(range[1], -r.z());
  }
  MPI_Allreduce(MPI_IN_PLACE, range, 2, MPI_DOUBLE, MPI_MIN, comm_);
  validity_.reset(local_, box_, contact_reach_, range[0], -range[1]);
  // Who sends whose ghost updates: both sides list them in id order.
  send_index_.assign(static_cast<std::size_t>(ranks_), {});
  receive_index_.assign(static_cast<std::size_t>(ranks_), {});
  for (std::size_t i = local_.fixed_count; i < own_end_; ++i) {
    grid_.ranks_near(local_.position[i], halo_, near);
    for (int r : near)
      if (r != rank_) send_index_[static_cast<std::size_t>(r)].push_back(static_cast<std::uint32_t>(i));
  }
  for (std::size_t i = own_end_; i < local_.size(); ++i)
    receive_index_[static_cast<std::size_t>(grid_.owner(local_.position[i]))].push_back(
        static_cast<std::uint32_t>(i));
  auto id_order = [&](std::uint32_t a, std::uint32_t b) { return local_.id[a] < local_.id[b]; };
  send_peers_.clear();
  receive_peers_.clear();
  for (int r = 0; r < ranks_; ++r) {
    auto& sends = send_index_[static_cast<std::size_t>(r)];
    auto& receives = receive_index_[static_cast<std::size_t>(r)];
    std::sort(sends.begin(), sends.end(), id_order);
    std::sort(receives.begin(), receives.end(), id_order);
    if (!sends.empty()) send_peers_.push_back(r);
    if (!receives.empty()) receive_peers_.push_back(r);
  }
  send_buffer_.resize(static_cast<std::size_t>(ranks_));
  receive_buffer_.resize(static_cast<std::size_t>(ranks_));
}

void DomainSimulation::redistribute() {
  const std::vector<std::size_t> index = local_.index_by_id();
  std::vector<int> near, near_second;
  // Each history from the ranks that own one of its particles (theirs is
  // right: the pair has been listed there since it was made) to every rank
  // that will hold one of them.
  std::vector<std::vector<HistoryRecord>> history_out(static_cast<std::size_t>(ranks_));
  for (const ContactHistory& c : list_.contacts(local_)) {
    const std::size_t i = index[static_cast<std::size_t>(c.id_first)];
    const std::size_t j = index[static_cast<std::size_t>(c.id_second)];
    if (!owns_[i] && !owns_[j]) continue;
    HistoryRecord h{
        run_id_[static_cast<std::size_t>(c.id_first)], run_id_[static_cast<std::size_t>(c.id_second)], {}};
    copy_to(c.tangential_displacement, h.tangential_displacement);
    grid_.ranks_near(local_.position[i], halo_, near);
    grid_.ranks_near(local_.position[j], halo_, near_second);
    near.insert(near.end(), near_second.begin(), near_second.end());
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    for (int r : near) history_out[static_cast<std::size_t>(r)].push_back(h);
  }
  // Own particles that left the domain go to their new owner.
  std::vector<std::vector<ParticleRecord>> migrants(static_cast<std::size_t>(ranks_));
  std::vector<ParticleRecord> own;
  for (std::size_t i = local_.fixed_count; i < own_end_; ++i) {
    const int owner = grid_.owner(local_.position[i]);
    const ParticleRecord r = record_of(local_, i, run_id(i));
    if (owner == rank_)
      own.push_back(r);
    else
      migrants[static_cast<std::size_t>(owner)].push_back(r);
  }
  const std::vector<ParticleRecord> arrived = exchange(comm_, migrants, exchanged_.rebuild_bytes);
  own.insert(own.end(), arrived.begin(), arrived.end());
  exchanged_.migrants += static_cast<std::int64_t>(arrived.size());
  // Each own particle to every other rank it is near, as a ghost.
  std::vector<std::vector<ParticleRecord>> ghost_out(static_cast<std::size_t>(ranks_));
  for (const ParticleRecord& r : own) {
    grid_.ranks_near(vec(r.position), halo_, near);
    for (int q : near)
      if (q != rank_) ghost_out[static_cast<std::size_t>(q)].push_back(r);
  }
  const std::vector<ParticleRecord> ghosts = exchange(comm_, ghost_out, exchanged_.rebuild_bytes);
  std::vector<HistoryRecord> histories = exchange(comm_, history_out, exchanged_.rebuild_bytes);
  assemble(own, ghosts, std::move(histories));
  ++exchanged_.rebuilds;
}

void DomainSimulation::update_ghosts() {
  std::vector<MPI_Request> requests;
  requests.reserve(send_peers_.size() + receive_peers_.size());
  for (int r : receive_peers_) {
    auto& buffer = receive_buffer_[static_cast<std::size_t>(r)];
    buffer.resize(receive_index_[static_cast<std::size_t>(r)].size());
    requests.emplace_back();
    MPI_Irecv(buffer.data(), detail::byte_count(buffer.size(), sizeof(GhostUpdate)), MPI_BYTE, r, kGhostTag,
              comm_, &requests.back());
  }
  for (int r : send_peers_) {
    const auto& sends = send_index_[static_cast<std::size_t>(r)];
    auto& buffer = send_buffer_[static_cast<std::size_t>(r)];
    buffer.resize(sends.size());
    for (std::size_t k = 0; k < sends.size(); ++k) {
      copy_to(local_.position[sends[k]], buffer[k].position);
      copy_to(local_.velocity[sends[k]], buffer[k].velocity);
      copy_to(local_.angular_velocity[sends[k]], buffer[k].angular_velocity);
    }
    const int bytes = detail::byte_count(buffer.size(), sizeof(GhostUpdate));
    exchanged_.ghost_update_bytes += bytes;
    requests.emplace_back();
    MPI_Isend(buffer.data(), bytes, MPI_BYTE, r, kGhostTag, comm_, &requests.back());
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  for (int r : receive_peers_) {
    const auto& receives = receive_index_[static_cast<std::size_t>(r)];
    const auto& buffer = receive_buffer_[static_cast<std::size_t>(r)];
    for (std::size_t k = 0; k < receives.size(); ++k) {
      local_.position[receives[k]] = vec(buffer[k].position);
      local_.velocity[receives[k]] = vec(buffer[k].velocity);
      local_.angular_velocity[receives[k]] = vec(buffer[k].angular_velocity);
    }
  }
}

bool DomainSimulation::rebuild_due() {
  // The layers' boxes joined over the ranks: the lows by their minimum and
  // the highs by their maximum, taken as the minimum of their negatives
  // (exact), in one reduction.
  std::vector<double>& boxes = validity_.joined_boxes();
  auto negate_highs = [&] {
    for (std::size_t at = 0; at < boxes.size(); at += 6)
      for (std::size_t a = 3; a < 6; ++a) boxes[at + a] = -boxes[at + a];
  };
  negate_highs();
  MPI_Allreduce(MPI_IN_PLACE, boxes.data(), static_cast<int>(boxes.size()), MPI_DOUBLE, MPI_MIN, comm_);
  negate_highs();
  return validity_.needs_rebuild(list_.skin());
}

void DomainSimulation::evaluate_contacts(double history_dt) {
  summary_ = evaluate_pairs(local_, box_, list_, parameters_.contact, history_dt);
  const double communication_start = wall_seconds();
  double largest = summary_.max_overlap_ratio;
  MPI_Allreduce(MPI_IN_PLACE, &largest, 1, MPI_DOUBLE, MPI_MAX, comm_);
  exchanged_.communication_seconds += wall_seconds() - communication_start;
  largest_overlap_ratio_ = largest;
  if (!(largest > parameters_.max_overlap_fraction)) return;
  // The particle of the worst pair, the lowest id among equals.
  struct {
    double ratio;
    int id;
  } worst{summary_.max_overlap_ratio, std::numeric_limits<int>::max()};
  if (list_.pair_count() > 0) {
    const std::size_t k = worst_overlap_pair(list_, local_);
    const std::size_t i = local_.is_fixed(list_.first[k]) ? list_.second[k] : list_.first[k];
    worst.id = run_id(i);
  }
  MPI_Allreduce(MPI_IN_PLACE, &worst, 1, MPI_DOUBLE_INT, MPI_MAXLOC, comm_);
  throw IntegrationError(step_, worst.id,
                         "overlap " + format_number(largest) +
                             " of the diameter exceeds max_overlap_fraction " +
                             format_number(parameters_.max_overlap_fraction) + " (time step too large?)");
}

void DomainSimulation::step() {
  const double step_start = wall_seconds();
  const double dt = parameters_.time_step;
  const std::size_t begin = local_.fixed_count;
  const std::size_t own = own_end_ - begin;
  const bool parallel = static_cast<std::ptrdiff_t>(own) > kParallelMinimum;
  int threads = 1;
  bool all_sane = true;
  validity_.prepare(parallel ? max_thread_count() : 1);
#pragma omp parallel if (parallel) reduction(&& : all_sane)
  {
    const int t = thread_index();
    if (t == 0) threads = thread_count();
    validity_.start(t);
    const std::size_t count = static_cast<std::size_t>(thread_count());
    const std::size_t t_index = static_cast<std::size_t>(t);
    for (std::size_t i = begin + own * t_index / count; i < begin + own * (t_index + 1) / count; ++i)
      if (!kick_and_drift(local_, box_, validity_, t, i, dt, inverse_mass_[i], inverse_inertia_[i], gravity_))
        all_sane = false;
  }
  ++step_;
  const double communication_start = wall_seconds();
  int sane = all_sane ? 1 : 0;
  MPI_Allreduce(MPI_IN_PLACE, &sane, 1, MPI_INT, MPI_MIN, comm_);
  if (sane == 0) {
    int worst = std::numeric_limits<int>::max();
    for (std::size_t i = begin; i < own_end_; ++i)
      if (!within_reach(local_, i)) worst = std::min(worst, static_cast<int>(run_id(i)));
    MPI_Allreduce(MPI_IN_PLACE, &worst, 1, MPI_INT, MPI_MIN, comm_);
    throw IntegrationError(step_, worst, "position or velocity is not finite or beyond 1e9 d");
  }
  validity_.finish(threads);
  // The rebuild's own work (sorting, the list) counts as communication
  // here: a rank's part of it is small, and it happens once in many steps.
  if (rebuild_due())
    redistribute();
  else
    update_ghosts();
  exchanged_.communication_seconds += wall_seconds() - communication_start;
  evaluate_contacts(dt);
  // Sums and the second half kick of the own particles (the ghosts' are their owners').
  const std::size_t own_after = own_end_ - local_.fixed_count;
  const auto end = static_cast<std::ptrdiff_t>(own_end_);
#pragma omp parallel for schedule(static) if (static_cast <std::ptrdiff_t>(own_after) > kParallelMinimum)
  for (std::ptrdiff_t i = static_cast<std::ptrdiff_t>(local_.fixed_count); i < end; ++i) {
    const auto own_i = static_cast<std::size_t>(i);
    sum_contacts(local_, list_, own_i);
    half_kick(local_, own_i, 0.5 * dt, inverse_mass_[own_i], inverse_inertia_[own_i], gravity_);
  }
  exchanged_.step_seconds += wall_seconds() - step_start;
}

void DomainSimulation::run(std::int64_t steps) {
  for (std::int64_t s = 0; s < steps; ++s) step();
}

void DomainSimulation::set_tilt_deg(double tilt_deg) {
  require_tilt(tilt_deg);
  tilt_deg_ = tilt_deg;
  gravity_ = gravity_vector(parameters_.gravity, tilt_deg);
}

template <std::size_t K, class Terms>
std::array<double, K> DomainSimulation::sum_mobile_by_id(Terms terms) const {
  struct Record {
    std::int64_t id;
    double term[K];
  };
  std::vector<Record> mine;
  mine.reserve(own_mobile_count());
  for (std::size_t i = local_.fixed_count; i < own_end_; ++i) {
    Record r{run_id(i), {}};
    terms(i, r.term);
    mine.push_back(r);
  }
  const std::vector<Record> all = gather(comm_, mine, 0);
  std::array<double, K> sums{};
  if (rank_ == 0) {
    // In id order from +0.0, where the fixed spheres' slots add +0.0,
    // which changes no bit.
    std::vector<double> slot(K * run_particle_count_, 0.0);
    for (const Record& r : all)
      std::copy(r.term, r.term + K, slot.begin() + static_cast<std::ptrdiff_t>(K * r.id));
    for (std::size_t id = 0; id < run_particle_count_; ++id)
      for (std::size_t c = 0; c < K; ++c) sums[c] += slot[K * id + c];
  }
  MPI_Bcast(sums.data(), static_cast<int>(K), MPI_DOUBLE, 0, comm_);
  return sums;
}

Energies DomainSimulation::energies() const {
  const auto [translational, rotational, gravitational] = sum_mobile_by_id<3>(
      [&](std::size_t i, double* out) { particle_energy_terms(local_, box_, gravity_, i, out); });
  // The pairs' elastic energies, each from the rank that owns its first
  // particle, summed in the order of (id_first, id_second) as
  // sum_pairs_by_ids adds them (the pairs apart add +0.0).
  std::vector<PairEnergyRecord> pairs;
  with_law(parameters_.contact, [&](const auto& law) {
    for (std::size_t k = 0; k < list_.pair_count(); ++k) {
      if (!owns_[list_.first[k]]) continue;
      const double energy = pair_elastic_energy(law, local_, box_, list_, k);
      if (energy != 0.0) pairs.push_back({run_id(list_.first[k]), run_id(list_.second[k]), energy});
    }
  });
  std::vector<PairEnergyRecord> all_pairs = gather(comm_, pairs, 0);
  double elastic = 0.0;
  if (rank_ == 0) {
    std::sort(all_pairs.begin(), all_pairs.end(), by_ids<PairEnergyRecord>);
    for (const PairEnergyRecord& r : all_pairs) elastic += r.energy;
  }
  MPI_Bcast(&elastic, 1, MPI_DOUBLE, 0, comm_);
  Energies e;
  e.kinetic_translational = translational;
  e.kinetic_rotational = rotational;
  e.gravitational = gravitational;
  e.elastic = elastic;
  return e;
}

PileSummary DomainSimulation::summary() const {
  // chute::summarize's arithmetic, on sums gathered in id order.
  PileSummary s;
  s.step = step_;
  s.time = time();
  s.mobile_count = run_particle_count_ - base_.size();
  s.base_surface = base_surface_;
  const Energies e = energies();
  const auto [vx, z] = sum_mobile_by_id<2>([&](std::size_t i, double* out) {
    out[0] = local_.velocity[i].x();
    out[1] = local_.position[i].z();
  });
  set_from_sums(s, e, vx, z);
  s.max_overlap_ratio = largest_overlap_ratio_;
  // Touching pairs, each counted where its first particle is owned.
  long touching = 0;
  for (std::size_t k = 0; k < list_.pair_count(); ++k)
    if (owns_[list_.first[k]] && list_.result[k].overlap > 0.0) ++touching;
  MPI_Allreduce(MPI_IN_PLACE, &touching, 1, MPI_LONG, MPI_SUM, comm_);
  s.contact_count = static_cast<std::size_t>(touching);
  return s;
}

std::vector<ParticleRecord> DomainSimulation::gather_mobile(int root) const {
  std::vector<ParticleRecord> own;
  own.reserve(own_mobile_count());
  for (std::size_t i = local_.fixed_count; i < own_end_; ++i) own.push_back(record_of(local_, i, run_id(i)));
  std::vector<ParticleRecord> mobile = gather(comm_, own, root);
  std::sort(mobile.begin(), mobile.end(),
            [](const ParticleRecord& a, const ParticleRecord& b) { return a.id < b.id; });
  return mobile;
}

Particles DomainSimulation::run_particles(const std::vector<ParticleRecord>& mobile) const {
  Particles p;
  p.reserve(base_.size() + mobile.size());
  for (const ParticleRecord& b : base_) add_record(p, b, b.id);
  for (const ParticleRecord& r : mobile) add_record(p, r, r.id);
  return p;
}

SimulationState DomainSimulation::state(int root) const {
  const std::vector<ParticleRecord> mobile = gather_mobile(root);
  const std::vector<std::size_t> index = local_.index_by_id();
  std::vector<HistoryRecord> mine;
  for (const ContactHistory& c : list_.contacts(local_)) {
    if (!owns_[index[static_cast<std::size_t>(c.id_first)]]) continue;  // its first particle's owner gives it
    HistoryRecord h{
        run_id_[static_cast<std::size_t>(c.id_first)], run_id_[static_cast<std::size_t>(c.id_second)], {}};
    copy_to(c.tangential_displacement, h.tangential_displacement);
    mine.push_back(h);
  }
  std::vector<HistoryRecord> histories = gather(comm_, mine, root);
  if (root >= 0 && rank_ != root) return {};
  std::sort(histories.begin(), histories.end(), by_ids<HistoryRecord>);
  SimulationState s;
  s.particles = run_particles(mobile);
  s.box = box_;
  s.parameters = parameters_;
  s.tilt_deg = tilt_deg_;
  s.step = step_;
  s.contacts.reserve(histories.size());
  for (const HistoryRecord& h : histories)
    s.contacts.push_back({h.id_first, h.id_second, vec(h.tangential_displacement)});
  return s;
}

PileSample DomainSimulation::pile_sample(int root) const {
  // The particles as state() gathers them (without the histories); each
  // touching pair from the rank that owns its first particle, as energies()
  // takes the pairs.
  const std::vector<ParticleRecord> mobile = gather_mobile(root);
  std::vector<PairForceRecord> mine;
  for (std::size_t k = 0; k < list_.pair_count(); ++k) {
    if (!owns_[list_.first[k]] || !(list_.result[k].overlap > 0.0)) continue;
    PairForceRecord r{run_id(list_.first[k]), run_id(list_.second[k]), {}};
    copy_to(list_.result[k].force_on_first, r.force_on_first);
    mine.push_back(r);
  }
  std::vector<PairForceRecord> pairs = gather(comm_, mine, root);
  if (root >= 0 && rank_ != root) return {};
  std::sort(pairs.begin(), pairs.end(), by_ids<PairForceRecord>);
  PileSample s;
  s.step = step_;
  s.time = time();
  s.base_surface = base_surface_;
  s.box = box_;
  s.particles = run_particles(mobile);
  s.index_by_id = s.particles.index_by_id();
  s.contacts.reserve(pairs.size());
  for (const PairForceRecord& r : pairs)
    s.contacts.push_back({static_cast<std::uint32_t>(s.index_by_id[static_cast<std::size_t>(r.id_first)]),
                          static_cast<std::uint32_t>(s.index_by_id[static_cast<std::size_t>(r.id_second)]),
                          vec(r.force_on_first)});
  return s;
}

}  // namespace chute::mpi
