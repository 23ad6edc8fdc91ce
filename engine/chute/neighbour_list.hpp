#pragma once
// Verlet list of candidate contact pairs with a skin, built from a cell grid
// and rebuilt before two particles that may meet can have closed the skin
// (list_validity.hpp decides when). Each pair carries its contact
// history (the tangential elastic displacement u_t), which survives
// rebuilds: it is keyed by the particles' stable ids, not by storage indices.
//
// Pair orientation: `first` is the particle with the lower id, so the pair's
// arithmetic is the same whatever the storage order.
//
// A scene pays only for what it uses: a frictionless one keeps no history
// (keeps_history false), and one whose particles all have the same diameter
// and mass keeps no per-pair constants (two shared rows serve every pair).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "chute/box.hpp"
#include "chute/cell_grid.hpp"
#include "chute/particles.hpp"

namespace chute {

// What the contact loop leaves for each pair, read back when each particle
// sums its contacts (and by the stress measurement). All zero when the pair
// is apart, so that adding it changes no sum (x + 0.0 == x exactly when the
// sum starts at +0.0), but for normal_force.
struct PairResult {
  Vec3 force_on_first;           // F_n + F_t on `first`; `second` receives the negative
  Vec3 normal_cross_tangential;  // n x F_t, from which both torques follow
  double overlap;                // delta
  // The law's signed normal force for every pair evaluated, touching or
  // not (apart, it is the law at zero overlap: 0 for Hertz, the damping
  // term for the linear law). No measurement reads it; it is stored, and
  // stored unconditionally, because that keeps the loop straight: selected
  // or left unwritten, GCC moves the frictionless law's velocity loads under
  // a branch and that loop runs scalar. It also pads the row to eight
  // doubles, one cache line (seven made the seed's scene 39 % slower).
  double normal_force;
};
static_assert(sizeof(PairResult) == 8 * sizeof(double));

// What a pair's law needs of its two particles that never changes while the
// list lives: read as one contiguous row per pair, not gathered from both
// particles at every step.
struct PairConstants {
  double diameter_first;
  double diameter_second;
  double effective_diameter;  // 2 d_i d_j / (d_i + d_j)
  double effective_mass;      // m_i m_j / (m_i + m_j), or the mobile one's mass against a fixed sphere
};

// One saved contact: the history of pair (id_first, id_second).
struct ContactHistory {
  std::int32_t id_first;
  std::int32_t id_second;
  Vec3 tangential_displacement;
};

class NeighbourList {
 public:
  explicit NeighbourList(double skin = 0.1, bool keeps_history = true)
      : skin_(skin), keeps_history_(keeps_history) {}

  double skin() const { return skin_; }
  // Whether the pairs carry a tangential history (false: the array is empty,
  // and saved histories given to build are dropped).
  bool keeps_history() const { return keeps_history_; }
  // The interaction range of the largest pair plus the skin.
  double cutoff(const Particles& particles) const;

  // Rebuilds the pairs from the current positions. Histories come from
  // `contacts` (sorted by (id_first, id_second)); pairs not in it start at zero.
  void build(const Particles& particles, const PeriodicBox& box, const std::vector<ContactHistory>& contacts);
  // The pairs with a nonzero history, sorted by ids: all that a rebuild or
  // a restart needs, since a pair missing from it starts from zero. (A pair
  // apart has zero history; one that touches has a nonzero one unless it
  // has never slid at all, and then its missing entry restores the same.)
  std::vector<ContactHistory> contacts(const Particles& particles) const;

  std::size_t pair_count() const { return first.size(); }

  // Whether every pair's constants are one of two shared rows (all particles
  // alike): `constants` is then empty.
  bool has_shared_constants() const { return shared_constants_; }
  // The shared row for a pair of two mobile particles, or of a mobile one
  // and a fixed one; meaningful only when has_shared_constants().
  const PairConstants& shared_constants(bool with_fixed) const { return shared_[with_fixed ? 1 : 0]; }
  // Pair k's constants, from whichever store holds them.
  PairConstants constants_of(std::size_t k, const Particles& particles) const {
    if (!shared_constants_) return constants[k];
    return shared_constants(particles.is_fixed(first[k]) || particles.is_fixed(second[k]));
  }
  // Pairs [0, contact_pairs_at_build()) touched or had a history at the
  // build; the rest were apart (zero results and histories then), and the
  // contact loop evaluates those only when they may touch or touched at
  // their last evaluation.
  std::size_t contact_pairs_at_build() const { return contact_pairs_at_build_; }
  std::size_t build_count() const { return builds_; }
  const CellGrid& grid() const { return grid_; }

  // Pair arrays (index k). Public for the contact loop, which owns their use.
  std::vector<std::uint32_t> first;
  std::vector<std::uint32_t> second;
  std::vector<PairConstants> constants;       // empty when has_shared_constants()
  std::vector<Vec3> tangential_displacement;  // empty unless keeps_history()
  std::vector<PairResult> result;

  // For each particle i, the pairs it belongs to as rows of a compressed
  // table, each row sorted by the partner's id. An entry e >= 0 means pair e
  // with i first; e < 0 means pair (-e - 1) with i second.
  std::vector<std::uint32_t> incidence_start;
  std::vector<std::int32_t> incidence;

  // Calls f(k) for every pair k in the order of (id_first, id_second), an
  // order that depends neither on storage nor on the build. `index_by_id`
  // is particles.index_by_id().
  template <class F>
  void for_each_pair_by_ids(const std::vector<std::size_t>& index_by_id, F f) const {
    for (std::size_t i : index_by_id)
      for (std::uint32_t e = incidence_start[i]; e < incidence_start[i + 1]; ++e)
        if (incidence[e] >= 0)
          f(static_cast<std::size_t>(incidence[e]));  // i is first: its partners in id order
  }

  // Memory held by the list, its history and its cell grid, in bytes.
  std::size_t memory_bytes() const;

 private:
  // Appends the pairs (i, j > i) of particles i in [begin, end), in the order of the search.
  void find_pairs(const Particles& particles, const PeriodicBox& box, std::size_t begin, std::size_t end,
                  std::vector<std::uint32_t>& out_first, std::vector<std::uint32_t>& out_second) const;
  // Orders the pairs: those that touch or have a history first, each part
  // in the search order.
  void put_contacts_first(const Particles& particles, const PeriodicBox& box);
  void build_constants(const Particles& particles);
  void build_incidence(const Particles& particles);
  // Fills cell_x_ .. cell_slot_ from the particles and the binned grid.
  void copy_in_cell_order(const Particles& particles);
  void restore_histories(const Particles& particles, const std::vector<ContactHistory>& contacts);

  double skin_;
  bool keeps_history_;
  bool shared_constants_ = false;
  PairConstants shared_[2] = {};
  std::size_t builds_ = 0;
  std::size_t contact_pairs_at_build_ = 0;
  CellGrid grid_;
  std::vector<std::uint32_t> scratch_row_start_;
  std::vector<std::int32_t> unsorted_incidence_;  // build_incidence's rows before their order by id
  // The search's copy of the particles in the grid's cell order (entry e is
  // particle grid_.particles_by_cell()[e]): position and half diameter, and
  // each particle's entry.
  std::vector<double> cell_x_, cell_y_, cell_z_, cell_half_;
  std::vector<std::uint32_t> cell_slot_;
  // Pairs found per block of particles, joined in block order (a fixed
  // number of blocks, so the result does not depend on the thread count).
  static constexpr std::size_t kBuildBlocks = 16;
  std::vector<std::vector<std::uint32_t>> scratch_first_;
  std::vector<std::vector<std::uint32_t>> scratch_second_;
};

}  // namespace chute
