#include "chute/particles.hpp"

#include <cstddef>

namespace chute {

void Particles::reserve(std::size_t n) {
  position.reserve(n);
  velocity.reserve(n);
  angular_velocity.reserve(n);
  force.reserve(n);
  torque.reserve(n);
  diameter.reserve(n);
  mass.reserve(n);
  id.reserve(n);
  image_x.reserve(n);
  image_y.reserve(n);
}

namespace {
template <class T>
void insert_at(std::vector<T>& v, std::size_t at, const T& value) {
  v.insert(v.begin() + static_cast<std::ptrdiff_t>(at), value);
}
template <class T>
void apply_order(std::vector<T>& v, const std::vector<std::size_t>& order) {
  std::vector<T> out;
  out.reserve(v.size());
  for (std::size_t k : order) out.push_back(v[k]);
  v.swap(out);
}
}  // namespace

void Particles::add(const Vec3& r, const Vec3& v, const Vec3& omega, double d, double m, bool fixed,
                    std::int32_t particle_id) {
  const std::size_t at = fixed ? fixed_count : size();
  insert_at(position, at, r);
  insert_at(velocity, at, v);
  insert_at(angular_velocity, at, omega);
  insert_at(force, at, Vec3(Vec3::Zero()));
  insert_at(torque, at, Vec3(Vec3::Zero()));
  insert_at(diameter, at, d);
  insert_at(mass, at, m);
  insert_at(id, at, particle_id);
  insert_at(image_x, at, 0);
  insert_at(image_y, at, 0);
  if (fixed) ++fixed_count;
}

std::vector<std::size_t> Particles::index_by_id() const {
  std::vector<std::size_t> index(size());
  for (std::size_t i = 0; i < size(); ++i) index[static_cast<std::size_t>(id[i])] = i;
  return index;
}

void Particles::permute(const std::vector<std::size_t>& order) {
  apply_order(position, order);
  apply_order(velocity, order);
  apply_order(angular_velocity, order);
  apply_order(force, order);
  apply_order(torque, order);
  apply_order(diameter, order);
  apply_order(mass, order);
  apply_order(id, order);
  apply_order(image_x, order);
  apply_order(image_y, order);
}

}  // namespace chute
