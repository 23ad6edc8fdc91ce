// LAMMPS data files: a scene survives a round trip bit for bit, file ids in
// any order map to our dense ids, and every kind of bad input is refused
// with an InputError that names the line.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "chute/errors.hpp"
#include "chute/scene.hpp"
#include "chute_io/lammps_data.hpp"
#include "small_pile.hpp"

namespace chute {
namespace {

using namespace chute_io;  // the reader and writer under test

Simulation small_scene() {
  SceneSpec spec = testing::small_pile(300, 8.0, 6.0);
  spec.settle_time = 1.0;
  spec.relax_time = 0.2;
  Simulation sim = build_scene(spec);
  sim.run(200);  // flowing a little: velocities and spins all nonzero
  return sim;
}

// Storage index of each id.
std::unordered_map<std::int32_t, std::size_t> index_by_id(const Particles& p) {
  std::unordered_map<std::int32_t, std::size_t> index;
  for (std::size_t i = 0; i < p.size(); ++i) index[p.id[i]] = i;
  return index;
}

// EXPECT_EQ on doubles is exact comparison, which is the point here.
void expect_vec_identical(const Vec3& a, const Vec3& b, const char* what, std::int32_t id) {
  for (int c = 0; c < 3; ++c) EXPECT_EQ(a[c], b[c]) << what << "[" << c << "] of particle " << id;
}

TEST(LammpsData, RoundTripOfASceneIsBitExact) {
  const Simulation sim = small_scene();
  Particles original = sim.particles();
  // Images are rarely crossed in a short run; set some, with both signs.
  for (std::size_t i = original.fixed_count; i < original.size(); ++i) {
    original.image_x[i] = static_cast<std::int32_t>(i % 7) - 3;
    original.image_y[i] = static_cast<std::int32_t>(i % 5) - 2;
  }
  std::stringstream file;
  write_lammps_data(file, original, sim.box(), "round trip test");
  const LammpsData read = read_lammps_data(file);

  EXPECT_EQ(read.box.length_x, sim.box().length_x);
  EXPECT_EQ(read.box.length_y, sim.box().length_y);
  const Particles& p = read.particles;
  ASSERT_EQ(p.size(), original.size());
  EXPECT_EQ(p.fixed_count, original.fixed_count);
  const auto index = index_by_id(p);
  ASSERT_EQ(index.size(), p.size()) << "ids must stay distinct";
  for (std::size_t i = 0; i < original.size(); ++i) {
    const std::int32_t id = original.id[i];
    ASSERT_EQ(index.count(id), 1u) << "id " << id << " lost";
    const std::size_t k = index.at(id);
    expect_vec_identical(p.position[k], original.position[i], "position", id);
    expect_vec_identical(p.velocity[k], original.velocity[i], "velocity", id);
    expect_vec_identical(p.angular_velocity[k], original.angular_velocity[i], "angular velocity", id);
    EXPECT_EQ(p.diameter[k], original.diameter[i]) << "particle " << id;
    EXPECT_EQ(p.mass[k], original.mass[i]) << "particle " << id;
    EXPECT_EQ(p.is_fixed(k), original.is_fixed(i)) << "particle " << id;
    EXPECT_EQ(p.image_x[k], original.image_x[i]) << "particle " << id;
    EXPECT_EQ(p.image_y[k], original.image_y[i]) << "particle " << id;
  }
}

TEST(LammpsData, WrittenDensityGivesLammpsTheUnitMass) {
  EXPECT_EQ(lammps_mass(1.0, lammps_density(1.0, 1.0)), 1.0);
  // Elsewhere exact or, where no double density hits the mass, one ulp off.
  for (const double d : {0.7, 0.8, 0.95, 1.05, 1.2, 1.3}) {
    const double m = sphere_mass(d);
    const double ulp = std::nextafter(m, 2.0 * m) - m;
    EXPECT_LE(std::abs(lammps_mass(d, lammps_density(m, d)) - m), ulp) << "d = " << d;
  }
}

const char* const kScrambledFile = R"(scrambled ids, gaps, a shifted box
3 atoms
2 atom types
-2 6 xlo xhi   # comments are allowed anywhere
0 5 ylo yhi
-1 9 zlo zhi

Atoms # sphere

  42 1 1 1.9098593171027443 1.5 2.5 3.5 1 -1 0
   7 2 1 1.9098593171027443 0.0 0.5 0.0
1000 1 1.1 2 3.0 4.0 5.0

Velocities

1000 0.1 0.2 0.3 0.4 0.5 0.6
7 0 0 0 0 0 0
42 -1 -2 -3 -4 -5 -6
)";

TEST(LammpsData, FileIdsInAnyOrderBecomeDenseRanks) {
  std::istringstream in(kScrambledFile);
  const LammpsData data = read_lammps_data(in);
  const Particles& p = data.particles;
  EXPECT_EQ(data.box.length_x, 8.0);
  EXPECT_EQ(data.box.length_y, 5.0);
  ASSERT_EQ(p.size(), 3u);
  ASSERT_EQ(p.fixed_count, 1u);
  // File id 7 -> 0 (the base particle, stored first), 42 -> 1, 1000 -> 2.
  EXPECT_EQ(p.id[0], 0);
  const auto index = index_by_id(p);
  const std::size_t a = index.at(1), b = index.at(2);
  EXPECT_FALSE(p.is_fixed(a));
  EXPECT_FALSE(p.is_fixed(b));
  EXPECT_EQ(p.position[0], Vec3(2.0, 0.5, 0.0));  // x relative to xlo = -2
  EXPECT_EQ(p.position[a], Vec3(3.5, 2.5, 3.5));
  EXPECT_EQ(p.velocity[a], Vec3(-1.0, -2.0, -3.0));
  EXPECT_EQ(p.angular_velocity[a], Vec3(-4.0, -5.0, -6.0));
  EXPECT_EQ(p.image_x[a], 1);
  EXPECT_EQ(p.image_y[a], -1);
  EXPECT_EQ(p.mass[a], 1.0);
  EXPECT_EQ(p.diameter[b], 1.1);
  EXPECT_EQ(p.velocity[b], Vec3(0.1, 0.2, 0.3));
  EXPECT_EQ(p.angular_velocity[b], Vec3(0.4, 0.5, 0.6));
  EXPECT_EQ(p.mass[b], lammps_mass(1.1, 2.0));
  EXPECT_EQ(p.image_x[b], 0);
}

TEST(LammpsData, VelocitiesDefaultToZero) {
  std::string text = kScrambledFile;
  text.resize(text.find("Velocities"));
  std::istringstream in(text);
  const Particles p = read_lammps_data(in).particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p.velocity[i], Vec3(Vec3::Zero()));
    EXPECT_EQ(p.angular_velocity[i], Vec3(Vec3::Zero()));
  }
}

// ---- malformed input: each case edits one line of a valid file.

const std::vector<std::string> kValidLines = {
    "valid file",             // 1
    "2 atoms",                // 2
    "2 atom types",           // 3
    "0 8 xlo xhi",            // 4
    "0 6 ylo yhi",            // 5
    "-1 10 zlo zhi",          // 6
    "",                       // 7
    "Atoms # sphere",         // 8
    "",                       // 9
    "1 2 1 1.9 1 1 0 0 0 0",  // 10
    "2 1 1 1.9 2 2 1 0 0 0",  // 11
    "",                       // 12
    "Velocities",             // 13
    "",                       // 14
    "1 0 0 0 0 0 0",          // 15
    "2 1 0 0 0 0 0",          // 16
};

std::string join(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& l : lines) text += l + "\n";
  return text;
}

struct BadCase {
  const char* name;
  std::size_t line;  // 1-based line to replace (0: none)
  const char* text;  // its replacement
  std::size_t keep;  // keep only this many lines (0: all)
  std::size_t expected_line;
  const char* expected_words;
  std::size_t cut = 0;  // characters cut off the end of the file
};

const BadCase kBadCases[] = {
    {"missing atom count", 2, "", 0, 8, "atom count"},
    {"missing atom types", 3, "", 0, 8, "atom type count"},
    {"missing box line", 5, "", 0, 8, "ylo yhi"},
    {"three atom types", 3, "3 atom types", 0, 3, "atom types"},
    {"unknown header line", 3, "2 bond types", 0, 3, "unknown header line"},
    {"too few columns", 11, "2 1 1 1.9 2 2", 0, 11, "columns"},
    {"too many columns", 11, "2 1 1 1.9 2 2 1 0 0", 0, 11, "columns"},
    {"unknown atom type", 11, "2 3 1 1.9 2 2 1 0 0 0", 0, 11, "unknown atom type 3"},
    {"zero atom id", 11, "0 1 1 1.9 2 2 1 0 0 0", 0, 11, "positive"},
    {"nan position", 11, "2 1 1 1.9 nan 2 1 0 0 0", 0, 11, "not a finite number"},
    {"infinite velocity", 16, "2 1 inf 0 0 0 0", 0, 16, "not a finite number"},
    {"overflowing number", 11, "2 1 1 1.9 1e999 2 1 0 0 0", 0, 11, "not a finite number"},
    {"garbage number", 11, "2 1 1 1.9 2x 2 1 0 0 0", 0, 11, "not a finite number"},
    {"zero diameter", 11, "2 1 0 1.9 2 2 1 0 0 0", 0, 11, "diameter"},
    {"negative density", 11, "2 1 1 -1.9 2 2 1 0 0 0", 0, 11, "density"},
    {"nonzero iz", 11, "2 1 1 1.9 2 2 1 0 0 1", 0, 11, "iz"},
    {"duplicate atom id", 11, "1 1 1 1.9 2 2 1 0 0 0", 0, 11, "duplicate atom id 1"},
    {"velocity of unknown atom", 16, "3 1 0 0 0 0 0", 0, 16, "unknown atom id 3"},
    {"velocity given twice", 16, "1 1 0 0 0 0 0", 0, 16, "second Velocities line"},
    {"fewer atoms than declared", 2, "3 atoms", 0, 13, "ends after 2 atoms"},
    {"more atoms than declared", 2, "1 atoms", 0, 11, "more atoms"},
    {"triclinic box", 6, "0 0 0 xy xz yz", 0, 6, "triclinic"},
    {"unsupported section", 13, "Masses", 0, 13, "unsupported section"},
    {"wrong atom style", 8, "Atoms # atomic", 0, 8, "atom_style"},
    {"truncated in the header", 0, "", 4, 4, "ends in the header"},
    {"truncated in Atoms", 0, "", 10, 10, "ends after 1 atoms"},
    {"truncated in a line", 0, "", 11, 11, "columns", 9},
    {"truncated in Velocities", 0, "", 15, 15, "ends after 1 lines"},
};

std::string bad_file(const BadCase& c) {
  std::vector<std::string> lines = kValidLines;
  if (c.line > 0) lines[c.line - 1] = c.text;
  if (c.keep > 0) lines.resize(c.keep);
  const std::string text = join(lines);
  return text.substr(0, text.size() - c.cut);
}

TEST(LammpsData, TheValidFileOfTheBadCasesReads) {
  std::istringstream in(join(kValidLines));
  EXPECT_EQ(read_lammps_data(in).particles.size(), 2u);
}

TEST(LammpsData, BadInputNamesTheLine) {
  for (const BadCase& c : kBadCases) {
    std::istringstream in(bad_file(c));
    try {
      read_lammps_data(in, "bad.data");
      ADD_FAILURE() << c.name << ": no error";
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_EQ(e.field(), "bad.data line " + std::to_string(c.expected_line)) << c.name << ": " << message;
      EXPECT_NE(message.find(c.expected_words), std::string::npos) << c.name << ": " << message;
    }
  }
}

TEST(LammpsData, EmptyInputAndMissingFileAreInputErrors) {
  std::istringstream empty("");
  EXPECT_THROW(read_lammps_data(empty), InputError);
  EXPECT_THROW(read_lammps_data(std::string("/nonexistent/dir/file.data")), InputError);
}

TEST(LammpsData, AReadSceneRuns) {
  const Simulation sim = small_scene();
  std::stringstream file;
  write_lammps_data(file, sim.particles(), sim.box(), "run test");
  LammpsData data = read_lammps_data(file);
  Simulation again(std::move(data.particles), data.box, sim.parameters(), sim.tilt_deg());
  EXPECT_NO_THROW(again.run(100));
}

}  // namespace
}  // namespace chute
