#pragma once
// Internal to chute_engine_mpi: what the ranks of a shared run send each
// other, as plain bytes (every rank is the same build on the same kind of
// machine: MPI_BYTE is enough and copies the bits).
#include <cstdint>
#include <type_traits>

#include "chute/neighbour_list.hpp"
#include "chute/particles.hpp"

namespace chute::mpi {

// One particle whole: a migrant, a new ghost, a base sphere, a gathered state.
struct ParticleRecord {
  double position[3];
  double velocity[3];
  double angular_velocity[3];
  double force[3];
  double torque[3];
  double diameter;
  double mass;
  std::int32_t id;  // the particle's id in the whole run
  std::int32_t image_x;
  std::int32_t image_y;
  std::int32_t fixed;
};
static_assert(std::is_trivially_copyable_v<ParticleRecord>);

// What a ghost needs from its owner after each drift.
struct GhostUpdate {
  double position[3];
  double velocity[3];
  double angular_velocity[3];
};
static_assert(std::is_trivially_copyable_v<GhostUpdate>);

// One contact history by the ids of the whole run.
struct HistoryRecord {
  std::int32_t id_first;
  std::int32_t id_second;
  double tangential_displacement[3];
};
static_assert(std::is_trivially_copyable_v<HistoryRecord>);

// One touching pair's elastic energy under its ids.
struct PairEnergyRecord {
  std::int32_t id_first;
  std::int32_t id_second;
  double energy;
};

// One touching pair's contact force on its first particle, under its ids.
struct PairForceRecord {
  std::int32_t id_first;
  std::int32_t id_second;
  double force_on_first[3];
};
static_assert(std::is_trivially_copyable_v<PairForceRecord>);

inline void copy_to(const Vec3& v, double* out) {
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
}
inline Vec3 vec(const double* in) { return Vec3(in[0], in[1], in[2]); }

inline ParticleRecord record_of(const Particles& p, std::size_t i, std::int32_t id) {
  ParticleRecord r{};
  copy_to(p.position[i], r.position);
  copy_to(p.velocity[i], r.velocity);
  copy_to(p.angular_velocity[i], r.angular_velocity);
  copy_to(p.force[i], r.force);
  copy_to(p.torque[i], r.torque);
  r.diameter = p.diameter[i];
  r.mass = p.mass[i];
  r.id = id;
  r.image_x = p.image_x[i];
  r.image_y = p.image_y[i];
  r.fixed = p.is_fixed(i) ? 1 : 0;
  return r;
}

// Appends the record as a particle under `local_id`; fixed ones must come
// before every mobile one (Particles::add).
inline void add_record(Particles& p, const ParticleRecord& r, std::int32_t local_id) {
  p.add(vec(r.position), vec(r.velocity), vec(r.angular_velocity), r.diameter, r.mass, r.fixed != 0,
        local_id);
  const std::size_t i = p.size() - 1;
  p.force[i] = vec(r.force);
  p.torque[i] = vec(r.torque);
  p.image_x[i] = r.image_x;
  p.image_y[i] = r.image_y;
}

}  // namespace chute::mpi
