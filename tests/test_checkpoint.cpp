// Checkpoints on disk: a run restored from a file continues bit for bit, the
// state survives the round trip exactly, and a damaged or foreign file is
// refused with a message that names the file and the problem.
#include <gtest/gtest.h>
#include <malloc.h>
#include <sys/resource.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>

#include "chute/errors.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"
#include "chute_files/hdf5_data.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_io/vector_data.hpp"
#include "test_util.hpp"

namespace chute_io {

namespace h5 = chute_files::h5;
namespace {

namespace fs = std::filesystem;
using chute::Particles;
using chute::Simulation;
using chute::SimulationState;
using chute::Vec3;

using chute::testing::expect_same_by_id;
using chute::testing::expect_same_contacts;
using chute::testing::same_bits;

// Piles built on first use, once per process (the preparation is the slow
// part): a flowing one for the restarts, a small one at rest for the rest.
const Simulation& flowing_pile() {
  static const Simulation sim = [] {
    chute::SceneSpec spec;
    spec.length_x = 10.0;
    spec.length_y = 6.0;
    spec.pile_count = 600;
    spec.tilt_deg = 30.0;
    spec.polydispersity = 0.05;
    Simulation s = chute::build_scene(spec);
    s.run(20000);  // 2 tau: flowing, the list rebuilt every few hundred steps
    return s;
  }();
  return sim;
}

const Simulation& small_pile() {
  static const Simulation sim = [] {
    chute::SceneSpec spec;
    spec.length_x = 6.0;
    spec.length_y = 6.0;
    spec.pile_count = 150;
    spec.base = chute::BaseKind::monolayer;
    return chute::build_scene(spec);
  }();
  return sim;
}

class Checkpoint : public chute::testing::TempDirTest {
 protected:
  // A valid checkpoint, as a starting point for damage.
  std::string valid_checkpoint(const std::string& name) const {
    const std::string path = file(name);
    write_checkpoint(path, small_pile().state(), CheckpointInfo{"{}", 7, 0});
    return path;
  }
};

// The FormatError that reading `path` throws, checked to name the file and
// to contain `expected`.
void expect_refused(const std::string& path, const std::string& expected) {
  try {
    read_checkpoint(path);
    ADD_FAILURE() << "read " << path << " without complaint, expected: " << expected;
  } catch (const FormatError& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
}

TEST_F(Checkpoint, RestoredFromFileContinuesBitForBit) {
  Simulation reference = flowing_pile();
  ASSERT_GT(chute::summarize(reference).mean_velocity_x, 0.2) << "the pile should be flowing";
  const std::int64_t start = reference.step_count();
  const std::int64_t tilt_change = start + 3000;
  const std::int64_t end = start + 6000;
  const std::size_t builds_before = reference.neighbour_list().build_count();
  const std::string path = file("run.h5");  // overwritten at each checkpoint, as a service would
  std::vector<Simulation> restored;
  for (std::int64_t s = start; s < end; ++s) {
    if (s == tilt_change) reference.set_tilt_deg(22.0);
    // At the start, between rebuilds, right after the tilt command, late on.
    if (s == start || s == start + 1437 || s == tilt_change || s == start + 4501) {
      write_checkpoint(path, reference.state(), CheckpointInfo{"scene", 1, 0});
      EXPECT_FALSE(fs::exists(path + ".tmp"));
      restored.push_back(Simulation::restore(read_checkpoint(path).state));
    }
    reference.step();
  }
  ASSERT_GT(reference.neighbour_list().build_count(), builds_before + 5)
      << "the flow should rebuild the list";
  ASSERT_EQ(restored.size(), 4u);
  for (Simulation& sim : restored) {
    SCOPED_TRACE("restored at step " + std::to_string(sim.step_count()));
    while (sim.step_count() < end) {  // replaying the tilt command at its step
      if (sim.step_count() == tilt_change) sim.set_tilt_deg(22.0);
      sim.step();
    }
    EXPECT_EQ(sim.tilt_deg(), 22.0);
    expect_same_by_id(reference.particles(), sim.particles());
    expect_same_contacts(reference.contacts(), sim.contacts());
  }
}

TEST_F(Checkpoint, RoundTripIsExactFieldByField) {
  const SimulationState state = flowing_pile().state();
  ASSERT_FALSE(state.contacts.empty());
  const CheckpointInfo info{"{\"name\": \"chute\", \"note\": \"<&> \xc3\xa9\"}", 0xFFFFFFFFFFFFFFFFull,
                            0x9E3779B97F4A7C15ull};
  const std::string path = file("state.h5");
  write_checkpoint(path, state, info);
  const CheckpointContents back = read_checkpoint(path);
  const Particles& a = state.particles;
  const Particles& b = back.state.particles;
  EXPECT_TRUE(same_bits(a.position, b.position) && same_bits(a.velocity, b.velocity) &&
              same_bits(a.angular_velocity, b.angular_velocity));
  EXPECT_TRUE(same_bits(a.force, b.force) && same_bits(a.torque, b.torque));
  EXPECT_TRUE(same_bits(a.diameter, b.diameter) && same_bits(a.mass, b.mass));
  EXPECT_TRUE(a.id == b.id && a.image_x == b.image_x && a.image_y == b.image_y &&
              a.fixed_count == b.fixed_count);
  EXPECT_TRUE(same_bits(state.box, back.state.box));
  EXPECT_TRUE(same_bits(state.parameters, back.state.parameters));
  EXPECT_TRUE(same_bits(state.tilt_deg, back.state.tilt_deg));
  EXPECT_EQ(state.step, back.state.step);
  expect_same_contacts(state.contacts, back.state.contacts);
  EXPECT_EQ(back.info.scene_description, info.scene_description);
  EXPECT_EQ(back.info.scene_seed, info.scene_seed);
  EXPECT_EQ(back.info.random_state, info.random_state);
  // Every dataset says its units and what it is.
  const chute_files::h5::File h5 = chute_files::h5::open_file(path);
  for (const char* name :
       {"scene", "particles/position", "particles/velocity", "particles/angular_velocity", "particles/force",
        "particles/torque", "particles/diameter", "particles/mass", "particles/id", "particles/image_x",
        "particles/image_y", "contacts/id_first", "contacts/id_second", "contacts/tangential_displacement"}) {
    const hid_t d = H5Dopen2(h5, name, H5P_DEFAULT);
    ASSERT_GE(d, 0) << name;
    EXPECT_FALSE(chute_files::h5::read_string_attribute(d, "units").empty()) << name;
    EXPECT_FALSE(chute_files::h5::read_string_attribute(d, "description").empty()) << name;
    H5Dclose(d);
  }
}

// Every byte of the parameter and box structs set to a distinct value: a
// field the file does not carry would come back as its default. (The
// checkpoint code also has static_asserts on the structs' sizes.)
TEST_F(Checkpoint, EveryParameterAndOddValuesSurvive) {
  SimulationState state = small_pile().state();
  static_assert(std::is_trivially_copyable_v<chute::EngineParameters> &&
                sizeof(chute::EngineParameters) % sizeof(double) == 0);
  std::vector<double> distinct(sizeof(chute::EngineParameters) / sizeof(double));
  for (std::size_t k = 0; k < distinct.size(); ++k) distinct[k] = 1.0 / 3.0 + static_cast<double>(k);
  std::memcpy(static_cast<void*>(&state.parameters), distinct.data(), sizeof(chute::EngineParameters));
  // The one field that is not a double takes its value that is not the default.
  state.parameters.contact.law = chute::ContactLaw::linear;
  state.box = {std::nextafter(10.0, 11.0), 6.000000000000001};
  state.tilt_deg = std::nextafter(30.0, 0.0);
  state.step = std::numeric_limits<std::int64_t>::max();
  state.contacts.clear();  // empty datasets round-trip too
  state.particles.velocity[5] = Vec3(-0.0, std::numeric_limits<double>::denorm_min(), 1e308);
  const std::string path = file("odd.h5");
  write_checkpoint(path, state, CheckpointInfo{});
  const CheckpointContents back = read_checkpoint(path);
  EXPECT_TRUE(same_bits(state.parameters, back.state.parameters));
  EXPECT_TRUE(same_bits(state.box, back.state.box));
  EXPECT_TRUE(same_bits(state.tilt_deg, back.state.tilt_deg));
  EXPECT_EQ(state.step, back.state.step);
  EXPECT_TRUE(back.state.contacts.empty());
  EXPECT_TRUE(same_bits(state.particles.velocity, back.state.particles.velocity));
  EXPECT_EQ(back.info.scene_description, "");
}

TEST_F(Checkpoint, RefusesFilesThatAreNotHdf5OrTruncated) {
  const std::string text = file("text.h5");
  std::ofstream(text) << "this is not HDF5\n";
  expect_refused(text, "not a readable HDF5 file");  // HDF5 adds: file signature not found

  const std::string valid = valid_checkpoint("valid.h5");
  const auto size = fs::file_size(valid);
  for (const std::uintmax_t length : {size / 2, std::uintmax_t{100}}) {
    const std::string cut = file("cut_" + std::to_string(length) + ".h5");
    fs::copy_file(valid, cut);
    fs::resize_file(cut, length);
    SCOPED_TRACE("truncated to " + std::to_string(length) + " of " + std::to_string(size) + " bytes");
    expect_refused(cut, "not a readable HDF5 file");  // HDF5 adds: truncated file: eof = ...
  }
  // A missing file is an I/O error, not a format error.
  try {
    read_checkpoint(file("absent.h5"));
    ADD_FAILURE() << "read a file that does not exist";
  } catch (const FormatError&) {
    ADD_FAILURE() << "a missing file is not a format error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("absent.h5"), std::string::npos) << e.what();
  }
}

TEST_F(Checkpoint, RefusesAnotherFormatOrANewerVersion) {
  const std::string other = valid_checkpoint("other.h5");
  {
    const h5::File f = h5::open_file(other, true);
    h5::check(H5Adelete(f, "format"), "delete");
    h5::write_string_attribute(f, "format", "chute-snapshots");
  }
  expect_refused(other, "format is 'chute-snapshots', expected 'chute-checkpoint'");

  const std::string newer = valid_checkpoint("newer.h5");
  {
    const h5::File f = h5::open_file(newer, true);
    const h5::Attribute version(H5Aopen(f, "version", H5P_DEFAULT), "open version");
    const std::int64_t two = 2;
    h5::check(H5Awrite(version, H5T_NATIVE_INT64, &two), "write version");
  }
  expect_refused(newer, "version 2 is newer than this reader");
}

// Replaces the one-dimensional dataset `name` by `values`, stored as `file_type`.
template <class T>
void replace(hid_t f, const char* name, const std::vector<T>& values,
             hid_t file_type = h5::TypeOf<T>::file()) {
  h5::check(H5Ldelete(f, name, H5P_DEFAULT), "delete");
  h5::write_raw(f, name, file_type, h5::TypeOf<T>::memory(), values.size(), 0, values.data());
}

TEST_F(Checkpoint, RefusesMissingInconsistentOrNonFiniteData) {
  auto damaged = [&](const std::string& name, const auto& damage) {
    const std::string path = valid_checkpoint(name);
    const h5::File f = h5::open_file(path, true);
    damage(f.get());
    return path;
  };
  const std::size_t n = small_pile().particles().size();
  expect_refused(damaged("missing.h5",
                         [](hid_t f) { h5::check(H5Ldelete(f, "particles/velocity", H5P_DEFAULT), "rm"); }),
                 "missing dataset particles/velocity");
  expect_refused(
      damaged("short.h5", [&](hid_t f) { replace(f, "particles/mass", std::vector<double>(n - 1, 1.0)); }),
      "particles/mass has " + std::to_string(n - 1) + " rows");
  expect_refused(
      damaged("pairs.h5", [](hid_t f) { replace(f, "contacts/id_second", std::vector<std::int32_t>(3)); }),
      "contacts: id_first, id_second and tangential_displacement have");
  expect_refused(damaged("unsorted.h5",
                         [](hid_t f) {  // two pairs swapped
                           for (const char* name : {"contacts/id_first", "contacts/id_second"}) {
                             auto ids = h5::read_array<std::int32_t>(f, name);
                             std::swap(ids.front(), ids.back());
                             replace(f, name, ids);
                           }
                         }),
                 "the contacts are not sorted by (id_first, id_second)");
  expect_refused(damaged("nan.h5",
                         [&](hid_t f) {
                           std::vector<Vec3> r = chute_io::read_vectors(f, "particles/position");
                           r[n / 2].y() = std::numeric_limits<double>::quiet_NaN();
                           h5::check(H5Ldelete(f, "particles/position", H5P_DEFAULT), "rm");
                           chute_io::write_vectors(f, "particles/position", r);
                         }),
                 "particles/position row " + std::to_string(n / 2));
  expect_refused(damaged("inf.h5",
                         [](hid_t f) {
                           const h5::Group p = h5::open_group(f, "parameters");
                           h5::check(H5Adelete(p, "k_n"), "rm");
                           h5::write_attribute(p, "k_n", std::numeric_limits<double>::infinity());
                         }),
                 "parameters/k_n is not finite");
  // Single precision would not round-trip: refused rather than converted.
  expect_refused(damaged("float.h5",
                         [&](hid_t f) {
                           replace(f, "particles/diameter", std::vector<double>(n, 1.0), H5T_IEEE_F32LE);
                         }),
                 "particles/diameter holds 4-byte float values, expected 8-byte float");
}

// What the file format accepts, Simulation::restore may still refuse.
TEST_F(Checkpoint, RestoreValidatesThePhysicsOfAReadState) {
  SimulationState state = small_pile().state();
  state.particles.diameter[3] = -1.0;
  const std::string path = file("negative.h5");
  write_checkpoint(path, state, CheckpointInfo{});
  EXPECT_THROW(Simulation::restore(read_checkpoint(path).state), chute::InputError);
}

TEST_F(Checkpoint, AFailedWriteLeavesThePreviousCheckpoint) {
  const std::string path = valid_checkpoint("kept.h5");
  const auto size = fs::file_size(path);
  // Text with a NUL cannot be stored: the write fails after the file was begun.
  const CheckpointInfo bad{std::string("a\0b", 3), 1, 0};
  EXPECT_THROW(write_checkpoint(path, small_pile().state(), bad), Error);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_EQ(fs::file_size(path), size);
  EXPECT_NO_THROW(read_checkpoint(path));

  try {
    write_checkpoint(file("no/such/dir/x.h5"), small_pile().state(), CheckpointInfo{});
    ADD_FAILURE() << "wrote into a missing folder";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/dir/x.h5"), std::string::npos) << e.what();
  }
}

// A checkpoint that meets a full disk (here a file-size limit of 4 kB, so
// that the writes past it fail with EFBIG) fails naming the reason, leaves
// nothing behind, and keeps no memory: HDF5 1.10.8 writing to the disk
// itself could not close such a file and kept about 0.7 MB of it per
// failure (LeakSanitizer), which a server retrying every few seconds piles up.
TEST_F(Checkpoint, WritesThatMeetAFullDiskKeepNoMemory) {
  const std::string path = valid_checkpoint("full.h5");
  const auto size = fs::file_size(path);
  const auto fail_once = [&] {
    try {
      write_checkpoint(path, small_pile().state(), CheckpointInfo{"{}", 7, 0});
      ADD_FAILURE() << "wrote past the file-size limit";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("File too large"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(path + ".tmp")) << "the temporary was left behind";
  };
  struct Limit {  // the limit for this process while the test runs; a write past it fails, no signal
    rlimit before{};
    void (*handler)(int) = nullptr;
    Limit() {
      handler = std::signal(SIGXFSZ, SIG_IGN);
      ::getrlimit(RLIMIT_FSIZE, &before);
      const rlimit small{4096, before.rlim_max};
      ::setrlimit(RLIMIT_FSIZE, &small);
    }
    ~Limit() {
      ::setrlimit(RLIMIT_FSIZE, &before);
      std::signal(SIGXFSZ, handler);
    }
  };
  {
    const Limit limit;
    fail_once();  // the first one sets up what later writes reuse
    const std::size_t before = mallinfo2().uordblks;
    for (int k = 0; k < 50; ++k) fail_once();
    const std::size_t after = mallinfo2().uordblks;
    EXPECT_LT(static_cast<double>(after) - static_cast<double>(before), 1e6)
        << "50 failed writes kept " << (after - before) << " bytes";
  }
  EXPECT_EQ(fs::file_size(path), size);
  EXPECT_NO_THROW(read_checkpoint(path));
}

}  // namespace
}  // namespace chute_io
