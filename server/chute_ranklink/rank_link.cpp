#include "chute_ranklink/rank_link.hpp"

#include <array>

namespace chute::ranklink {

Writer& Writer::put_string(std::string_view text) {
  put(static_cast<std::uint64_t>(text.size()));
  bytes_.append(text);
  return *this;
}

Writer& Writer::put_vectors(const std::vector<Vec3>& values) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  put(static_cast<std::uint64_t>(values.size()));
  bytes_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(Vec3));
  return *this;
}

std::vector<Vec3> Reader::get_vectors() {
  const auto count = get<std::uint64_t>();
  if (count > bytes_.size() / sizeof(Vec3)) fail();
  std::vector<Vec3> values(static_cast<std::size_t>(count));
  std::memcpy(static_cast<void*>(values.data()), take(values.size() * sizeof(Vec3)),
              values.size() * sizeof(Vec3));
  return values;
}

std::string Reader::get_string() {
  const auto count = get<std::uint64_t>();
  if (count > bytes_.size()) fail();
  return std::string(take(static_cast<std::size_t>(count)), static_cast<std::size_t>(count));
}

const char* Reader::take(std::size_t n) {
  if (n > bytes_.size()) fail();
  const char* at = bytes_.data();
  bytes_.remove_prefix(n);
  return at;
}

void Reader::fail() {
  throw std::runtime_error(
      "the link to the run's MPI job: a message of the wrong length (not the same build?)");
}

std::string encode(const PileSample& s) {
  Writer w;
  const Particles& p = s.particles;
  w.put(s.step).put(s.time).put(s.base_surface).put(s.box).put(static_cast<std::uint64_t>(p.fixed_count));
  w.put_vectors(p.position).put_vectors(p.velocity).put_vectors(p.angular_velocity);
  w.put_vectors(p.force).put_vectors(p.torque).put_vector(p.diameter).put_vector(p.mass);
  w.put_vector(p.id).put_vector(p.image_x).put_vector(p.image_y);
  std::vector<std::uint32_t> first, second;
  std::vector<Vec3> force;
  for (const TouchingPair& c : s.contacts) {
    first.push_back(c.first);
    second.push_back(c.second);
    force.push_back(c.force_on_first);
  }
  w.put_vector(first).put_vector(second).put_vectors(force);
  return w.take();
}

PileSample decode_sample(std::string_view bytes) {
  Reader r(bytes);
  PileSample s;
  s.step = r.get<std::int64_t>();
  s.time = r.get<double>();
  s.base_surface = r.get<double>();
  s.box = r.get<PeriodicBox>();
  Particles& p = s.particles;
  p.fixed_count = static_cast<std::size_t>(r.get<std::uint64_t>());
  p.position = r.get_vectors();
  p.velocity = r.get_vectors();
  p.angular_velocity = r.get_vectors();
  p.force = r.get_vectors();
  p.torque = r.get_vectors();
  p.diameter = r.get_vector<double>();
  p.mass = r.get_vector<double>();
  p.id = r.get_vector<std::int32_t>();
  p.image_x = r.get_vector<std::int32_t>();
  p.image_y = r.get_vector<std::int32_t>();
  const auto first = r.get_vector<std::uint32_t>();
  const auto second = r.get_vector<std::uint32_t>();
  const std::vector<Vec3> force = r.get_vectors();
  r.expect_end();
  const auto refuse = [](const char* why) {
    throw std::runtime_error(std::string("the link to the run's MPI job: a pile sample ") + why);
  };
  const std::size_t n = p.position.size();
  for (std::size_t size : {p.velocity.size(), p.angular_velocity.size(), p.force.size(), p.torque.size(),
                           p.diameter.size(), p.mass.size(), p.id.size(), p.image_x.size(), p.image_y.size()})
    if (size != n || p.fixed_count > n) refuse("of inconsistent lengths");
  std::vector<char> seen(n, 0);
  for (std::int32_t id : p.id) {
    if (id < 0 || static_cast<std::size_t>(id) >= n || seen[static_cast<std::size_t>(id)] != 0)
      refuse("whose ids are not 0 to n - 1");
    seen[static_cast<std::size_t>(id)] = 1;
  }
  s.index_by_id = p.index_by_id();
  if (second.size() != first.size() || force.size() != first.size()) refuse("of inconsistent pairs");
  s.contacts.reserve(first.size());
  for (std::size_t k = 0; k < first.size(); ++k) {
    if (first[k] >= n || second[k] >= n) refuse("whose pair names no particle");
    s.contacts.push_back({first[k], second[k], force[k]});
  }
  return s;
}

namespace {

// A frame's columns, in the one order both ends use.
template <class Frame>
auto columns(Frame& f) {
  return std::array{&f.z,
                    &f.particle_count,
                    &f.volume_fraction,
                    &f.velocity_x,
                    &f.velocity_y,
                    &f.velocity_z,
                    &f.spin_x,
                    &f.spin_y,
                    &f.spin_z,
                    &f.temperature_x,
                    &f.temperature_y,
                    &f.temperature_z,
                    &f.temperature,
                    &f.strain_rate,
                    &f.stress_kinetic[kXX],
                    &f.stress_kinetic[kYY],
                    &f.stress_kinetic[kZZ],
                    &f.stress_kinetic[kXY],
                    &f.stress_kinetic[kXZ],
                    &f.stress_kinetic[kYZ],
                    &f.stress_contact[kXX],
                    &f.stress_contact[kYY],
                    &f.stress_contact[kZZ],
                    &f.stress_contact[kXY],
                    &f.stress_contact[kXZ],
                    &f.stress_contact[kYZ]};
}

}  // namespace

std::string encode(const StepReply& reply) {
  Writer w;
  w.put(reply.step).put(static_cast<std::uint8_t>(reply.summary ? 1 : 0));
  if (reply.summary) w.put(*reply.summary);
  w.put(static_cast<std::uint8_t>(reply.frame ? 1 : 0));
  if (reply.frame) {
    const ProfileFrame& f = *reply.frame;
    w.put(f.start_step).put(f.end_step).put(f.start_time).put(f.end_time).put(f.samples);
    for (const std::vector<double>* column : columns(f)) w.put_vector(*column);
  }
  return w.take();
}

StepReply decode_step_reply(std::string_view bytes) {
  Reader r(bytes);
  StepReply reply;
  reply.step = r.get<std::int64_t>();
  if (r.get<std::uint8_t>() != 0) reply.summary = r.get<PileSummary>();
  if (r.get<std::uint8_t>() != 0) {
    ProfileFrame& f = reply.frame.emplace();
    f.start_step = r.get<std::int64_t>();
    f.end_step = r.get<std::int64_t>();
    f.start_time = r.get<double>();
    f.end_time = r.get<double>();
    f.samples = r.get<int>();
    for (std::vector<double>* column : columns(f)) {
      *column = r.get_vector<double>();
      if (column->size() != f.z.size())
        throw std::runtime_error("the link to the run's MPI job: a profile frame of inconsistent lengths");
    }
  }
  r.expect_end();
  return reply;
}

std::string encode(const MeasureStart& start) { return Writer().put(start).take(); }

MeasureStart decode_measure_start(std::string_view bytes) {
  Reader r(bytes);
  const auto start = r.get<MeasureStart>();
  r.expect_end();
  return start;
}

std::string encode(const CheckpointRequest& c) {
  return Writer().put_string(c.path).put_string(c.scene_description).put(c.scene_seed).take();
}

CheckpointRequest decode_checkpoint(std::string_view bytes) {
  Reader r(bytes);
  CheckpointRequest c;
  c.path = r.get_string();
  c.scene_description = r.get_string();
  c.scene_seed = r.get<std::uint64_t>();
  r.expect_end();
  return c;
}

std::string message(Op op, std::string_view payload) {
  std::string m(1, static_cast<char>(op));
  m.append(payload);
  return m;
}

std::string reply(Status status, std::string_view payload) {
  std::string m(1, static_cast<char>(status));
  m.append(payload);
  return m;
}

}  // namespace chute::ranklink
