#include "chute/state_checksum.hpp"

#include <cstdio>

namespace chute {

namespace {

class Fnv1a {
 public:
  template <class T>
  void add(const T& value) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(&value);
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      hash_ ^= bytes[i];
      hash_ *= 0x100000001b3ull;
    }
  }
  void add(const Vec3& v) {
    add(v.x());
    add(v.y());
    add(v.z());
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ull;
};

}  // namespace

std::uint64_t state_checksum(const SimulationState& state) {
  const Particles& p = state.particles;
  Fnv1a h;
  h.add(static_cast<std::uint64_t>(p.size()));
  h.add(static_cast<std::uint64_t>(p.fixed_count));
  for (const std::size_t i : p.index_by_id()) {
    h.add(p.id[i]);
    h.add(p.position[i]);
    h.add(p.velocity[i]);
    h.add(p.angular_velocity[i]);
    h.add(p.force[i]);
    h.add(p.torque[i]);
    h.add(p.diameter[i]);
    h.add(p.mass[i]);
    h.add(p.image_x[i]);
    h.add(p.image_y[i]);
  }
  for (const ContactHistory& c : state.contacts) {
    h.add(c.id_first);
    h.add(c.id_second);
    h.add(c.tangential_displacement);
  }
  h.add(state.box.length_x);
  h.add(state.box.length_y);
  h.add(state.tilt_deg);
  h.add(state.step);
  return h.value();
}

std::string state_checksum_hex(const SimulationState& state) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(state_checksum(state)));
  return text;
}

}  // namespace chute
