#include "chute_io/checkpoint.hpp"

#include <array>
#include <cmath>
#include <filesystem>
#include <type_traits>
#include <utility>

#include "chute/errors.hpp"
#include "chute_files/files.hpp"
#include "chute_files/hdf5_data.hpp"
#include "chute_io/vector_data.hpp"

namespace chute_io {

namespace h5 = chute_files::h5;

namespace {
using chute::EngineParameters;
using chute::Particles;
using chute::SimulationState;
using chute::Vec3;

// The tables below name every field of the state once, for the writer, the
// reader and the checks alike. The static_asserts break the build when a
// field is added to one of the engine's structs: add it to the table (and
// so to the file, bumping kCheckpointVersion if old files cannot supply it).
template <class P>  // P = EngineParameters or const EngineParameters
auto parameter_fields(P& p) {
  return std::array{std::pair{"k_n", &p.contact.k_n},
                    std::pair{"k_t", &p.contact.k_t},
                    std::pair{"gamma_n", &p.contact.gamma_n},
                    std::pair{"gamma_t", &p.contact.gamma_t},
                    std::pair{"mu", &p.contact.mu},
                    std::pair{"time_step", &p.time_step},
                    std::pair{"gravity", &p.gravity},
                    std::pair{"skin", &p.skin},
                    std::pair{"max_overlap_fraction", &p.max_overlap_fraction},
                    std::pair{"max_impact_speed", &p.max_impact_speed}};
}
template <class P>  // P = Particles or const Particles
auto vector_fields(P& p) {
  return std::array{std::pair{"position", &p.position}, std::pair{"velocity", &p.velocity},
                    std::pair{"angular_velocity", &p.angular_velocity}, std::pair{"force", &p.force},
                    std::pair{"torque", &p.torque}};
}
template <class P>
auto scalar_fields(P& p) {
  return std::array{std::pair{"diameter", &p.diameter}, std::pair{"mass", &p.mass}};
}
template <class P>
auto integer_fields(P& p) {
  return std::array{std::pair{"id", &p.id}, std::pair{"image_x", &p.image_x},
                    std::pair{"image_y", &p.image_y}};
}

constexpr std::size_t kParameterCount =
    std::tuple_size_v<decltype(parameter_fields(std::declval<EngineParameters&>()))>;
// Five doubles and the law (saved by name, as the attribute contact_law).
static_assert(sizeof(chute::ContactParameters) == 6 * sizeof(double), "a contact parameter is not saved");
static_assert(sizeof(EngineParameters) == (kParameterCount + 1) * sizeof(double),
              "an engine parameter is not saved");
static_assert(sizeof(chute::PeriodicBox) == 2 * sizeof(double), "a box field is not saved");
static_assert(sizeof(Particles) == 10 * sizeof(std::vector<double>) + sizeof(std::size_t),
              "a particle array is not saved");
static_assert(sizeof(chute::ContactHistory) == 2 * sizeof(std::int32_t) + sizeof(Vec3),
              "a contact history field is not saved");
static_assert(sizeof(SimulationState) ==
                  sizeof(Particles) + sizeof(chute::PeriodicBox) + sizeof(EngineParameters) + sizeof(double) +
                      sizeof(std::int64_t) + sizeof(std::vector<chute::ContactHistory>),
              "a field of SimulationState is not saved");

// Datasets are named by their path from the root, which the messages repeat.
std::string in_particles(const char* name) { return std::string("particles/") + name; }

bool finite(const Vec3& v) { return v.allFinite(); }
bool finite(double x) { return std::isfinite(x); }

// What makes `state` unreadable as a checkpoint, or "" if nothing does. The
// physics (positive diameters, a stable time step, ...) is left to
// Simulation::restore, which knows it.
std::string find_problem(const SimulationState& state) {
  const Particles& p = state.particles;
  const std::size_t n = p.size();
  std::string problem;
  auto check_array = [&](const char* name, const auto& values) {
    if (!problem.empty()) return;
    if (values.size() != n) {
      problem = std::string("particles/") + name + " has " + std::to_string(values.size()) +
                " rows, particles/position has " + std::to_string(n);
      return;
    }
    if constexpr (!std::is_integral_v<typename std::decay_t<decltype(values)>::value_type>)
      for (std::size_t i = 0; i < n; ++i)
        if (!finite(values[i])) {
          problem = std::string("particles/") + name + " row " + std::to_string(i) + " (particle id " +
                    std::to_string(p.id.size() == n ? p.id[i] : -1) + ") is not finite";
          return;
        }
  };
  for (auto [name, values] : integer_fields(p)) check_array(name, *values);
  for (auto [name, values] : vector_fields(p)) check_array(name, *values);
  for (auto [name, values] : scalar_fields(p)) check_array(name, *values);
  if (!problem.empty()) return problem;
  if (p.fixed_count > n)
    return "particles: fixed_count " + std::to_string(p.fixed_count) + " exceeds the " + std::to_string(n) +
           " particles";
  // The engine's restore finds each history by a scan that trusts these
  // (an id out of range would index out of bounds, an unsorted or reversed
  // pair would lose its history silently), so they are checked here.
  const auto ids = static_cast<std::int64_t>(n);
  for (std::size_t k = 0; k < state.contacts.size(); ++k) {
    const chute::ContactHistory& c = state.contacts[k];
    const std::string row = "contacts row " + std::to_string(k) + " (" + std::to_string(c.id_first) + ", " +
                            std::to_string(c.id_second) + ")";
    if (c.id_first < 0 || c.id_first >= c.id_second || c.id_second >= ids)
      return row + ": the ids (a, b) must satisfy 0 <= a < b < " + std::to_string(n);
    if (k > 0 && std::pair(state.contacts[k - 1].id_first, state.contacts[k - 1].id_second) >=
                     std::pair(c.id_first, c.id_second))
      return row + ": the contacts are not sorted by (id_first, id_second) without repeats";
    if (!finite(c.tangential_displacement)) return row + ": tangential_displacement is not finite";
  }
  for (auto [name, value] : parameter_fields(state.parameters))
    if (!finite(*value)) return std::string("parameters/") + name + " is not finite";
  if (!finite(state.box.length_x) || !finite(state.box.length_y)) return "box: a length is not finite";
  if (!finite(state.tilt_deg)) return "tilt_deg is not finite";
  return "";
}

// Units and descriptions of every dataset (d = m = g = 1, time in tau).
void describe_contents(hid_t file) {
  const char* table[][3] = {
      {"scene", "text", "the run's scene (the service writes its chute.v1.Scene as JSON)"},
      {"particles/position", "d", "centres, wrapped into the periodic box (n x 3), in storage order"},
      {"particles/velocity", "sqrt(g d)", "velocities (n x 3)"},
      {"particles/angular_velocity", "sqrt(g/d)", "angular velocities (n x 3)"},
      {"particles/force", "m g", "contact forces of the last step (n x 3)"},
      {"particles/torque", "m g d", "contact torques of the last step (n x 3)"},
      {"particles/diameter", "d", "diameters"},
      {"particles/mass", "m", "masses"},
      {"particles/id", "1", "particle ids, dense in [0, n); the first fixed_count rows are the fixed base"},
      {"particles/image_x", "1", "periodic images crossed in x: unwrapped x = x + image_x L_x"},
      {"particles/image_y", "1", "periodic images crossed in y: unwrapped y = y + image_y L_y"},
      {"contacts/id_first", "1", "the smaller particle id of each contact with a tangential history"},
      {"contacts/id_second", "1", "the larger particle id of each contact"},
      {"contacts/tangential_displacement", "d", "the contact's tangential elastic displacement u_t (m x 3)"}};
  for (const auto& [name, units, description] : table) h5::describe(file, name, units, description);
  h5::write_string_attribute(file, "units",
                             "d = m = g = 1: lengths in d, masses in m, time in tau = sqrt(d/g)");
}

void write_contents(hid_t file, const SimulationState& state, const CheckpointInfo& info) {
  h5::write_string_attribute(file, "format", kCheckpointFormat);
  h5::write_attribute<std::int64_t>(file, "version", kCheckpointVersion);
  h5::write_attribute<std::int64_t>(file, "step", state.step);
  h5::write_attribute(file, "tilt_deg", state.tilt_deg);
  h5::write_attribute<std::uint64_t>(file, "scene_seed", info.scene_seed);
  h5::write_attribute<std::uint64_t>(file, "random_state", info.random_state);
  h5::write_string_dataset(file, "scene", info.scene_description);

  const h5::Group box = h5::create_group(file, "box");
  h5::write_attribute(box, "length_x", state.box.length_x);
  h5::write_attribute(box, "length_y", state.box.length_y);

  const h5::Group parameters = h5::create_group(file, "parameters");
  for (auto [name, value] : parameter_fields(state.parameters)) h5::write_attribute(parameters, name, *value);
  h5::write_string_attribute(parameters, "contact_law", chute::to_string(state.parameters.contact.law));

  const Particles& p = state.particles;
  const h5::Group particles = h5::create_group(file, "particles");
  h5::write_attribute<std::uint64_t>(particles, "fixed_count", p.fixed_count);
  for (auto [name, values] : vector_fields(p)) write_vectors(file, in_particles(name), *values);
  for (auto [name, values] : scalar_fields(p)) h5::write_array(file, in_particles(name), *values);
  for (auto [name, values] : integer_fields(p)) h5::write_array(file, in_particles(name), *values);

  // The histories as three columns (h5dump and numpy read them directly).
  const std::size_t m = state.contacts.size();
  std::vector<std::int32_t> id_first(m), id_second(m);
  std::vector<Vec3> displacement(m);
  for (std::size_t k = 0; k < m; ++k) {
    id_first[k] = state.contacts[k].id_first;
    id_second[k] = state.contacts[k].id_second;
    displacement[k] = state.contacts[k].tangential_displacement;
  }
  h5::create_group(file, "contacts");
  h5::write_array(file, "contacts/id_first", id_first);
  h5::write_array(file, "contacts/id_second", id_second);
  write_vectors(file, "contacts/tangential_displacement", displacement);
  describe_contents(file);
}

void check_format(hid_t file) {
  const htri_t has_format = H5Aexists(file, "format");
  if (has_format < 0) h5::fail("cannot read the root attributes");
  if (has_format == 0) throw Error("not a chute checkpoint: the root has no attribute 'format'");
  const std::string format = h5::read_string_attribute(file, "format");
  if (format != kCheckpointFormat)
    throw Error("format is '" + format + "', expected '" + std::string(kCheckpointFormat) + "'");
  const auto version = h5::read_attribute<std::int64_t>(file, "version");
  if (version > kCheckpointVersion)
    throw Error("version " + std::to_string(version) +
                " is newer than this reader, which knows versions up to " +
                std::to_string(kCheckpointVersion));
  if (version < 1) throw Error("version " + std::to_string(version) + " is not a valid version");
}

CheckpointContents read_contents(const std::string& path) {
  const h5::File file = h5::open_file(path);
  check_format(file);
  CheckpointContents out;
  SimulationState& state = out.state;
  state.step = h5::read_attribute<std::int64_t>(file, "step");
  state.tilt_deg = h5::read_attribute<double>(file, "tilt_deg");
  out.info.scene_seed = h5::read_attribute<std::uint64_t>(file, "scene_seed");
  out.info.random_state = h5::read_attribute<std::uint64_t>(file, "random_state");
  out.info.scene_description = h5::read_string_dataset(file, "scene");

  const h5::Group box = h5::open_group(file, "box");
  state.box.length_x = h5::read_attribute<double>(box, "length_x");
  state.box.length_y = h5::read_attribute<double>(box, "length_y");

  const h5::Group parameters = h5::open_group(file, "parameters");
  for (auto [name, value] : parameter_fields(state.parameters))
    *value = h5::read_attribute<double>(parameters, std::string(name));
  // Files from before the linear law have no contact_law: theirs was Hertz's.
  const htri_t has_law = H5Aexists(parameters, "contact_law");
  if (has_law < 0) h5::fail("cannot read the attributes of /parameters");
  if (has_law > 0) {
    const std::string law = h5::read_string_attribute(parameters, "contact_law");
    try {
      state.parameters.contact.law = chute::parse_contact_law(law);
    } catch (const chute::InputError&) {
      throw Error("parameters: contact_law '" + law + "' is not a known law (hertz or linear)");
    }
  }

  Particles& p = state.particles;
  const h5::Group particles = h5::open_group(file, "particles");
  p.fixed_count = h5::read_attribute<std::uint64_t>(particles, "fixed_count");
  for (auto [name, values] : vector_fields(p)) *values = read_vectors(file, in_particles(name));
  for (auto [name, values] : scalar_fields(p)) *values = h5::read_array<double>(file, in_particles(name));
  for (auto [name, values] : integer_fields(p))
    *values = h5::read_array<std::int32_t>(file, in_particles(name));

  const auto id_first = h5::read_array<std::int32_t>(file, "contacts/id_first");
  const auto id_second = h5::read_array<std::int32_t>(file, "contacts/id_second");
  const auto displacement = read_vectors(file, "contacts/tangential_displacement");
  if (id_second.size() != id_first.size() || displacement.size() != id_first.size())
    throw Error("contacts: id_first, id_second and tangential_displacement have " +
                std::to_string(id_first.size()) + ", " + std::to_string(id_second.size()) + " and " +
                std::to_string(displacement.size()) + " rows");
  state.contacts.resize(id_first.size());
  for (std::size_t k = 0; k < id_first.size(); ++k)
    state.contacts[k] = chute::ContactHistory{id_first[k], id_second[k], displacement[k]};

  if (const std::string problem = find_problem(state); !problem.empty()) throw Error(problem);
  return out;
}
}  // namespace

void write_checkpoint(const std::string& path, const SimulationState& state, const CheckpointInfo& info) {
  if (const std::string problem = find_problem(state); !problem.empty())
    throw Error("writing checkpoint '" + path + "': the state could not be read back: " + problem);
  // Made in memory and written by write_file_atomically, so that a full
  // disk fails our write, never HDF5's (h5::create_in_memory says why).
  try {
    std::string image;
    {
      h5::File file = h5::create_in_memory(path);
      write_contents(file, state, info);
      image = h5::image_of(file, path);
      file.close("cannot close the in-memory file " + path);
    }
    chute_files::write_file_atomically(path, image);
  } catch (const Error& e) {
    throw Error("writing checkpoint '" + path + "': " + e.what());
  }
}

std::int64_t read_checkpoint_step(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    throw Error("reading checkpoint '" + path + "': no such file");
  try {
    const h5::File file = h5::open_file(path);
    check_format(file);
    return h5::read_attribute<std::int64_t>(file, "step");
  } catch (const Error& e) {
    throw FormatError(path, e.what());
  }
}

CheckpointContents read_checkpoint(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    throw Error("reading checkpoint '" + path + "': no such file");
  try {
    return read_contents(path);
  } catch (const Error& e) {
    throw FormatError(path, e.what());
  }
}

}  // namespace chute_io
