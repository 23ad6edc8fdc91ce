// Snapshot series: the .h5 holds each snapshot's particles exactly, the .xmf
// describes them as a time series a viewer can open, and a writer killed
// without closing leaves both readable.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "chute/scene.hpp"
#include "chute_files/hdf5_data.hpp"
#include "chute_io/snapshot.hpp"
#include "chute_io/vector_data.hpp"
#include "test_util.hpp"

namespace chute_io {

namespace h5 = chute_files::h5;
namespace {

namespace fs = std::filesystem;
using chute::Particles;

struct Written {
  Particles particles;  // in storage order at the time of writing
  std::int64_t step;
  double time;
};

using chute::testing::same_bits;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// Every value of the string attribute `name="..."` in document order.
std::vector<std::string> attribute_values(const std::string& text, const std::string& name) {
  std::vector<std::string> values;
  const std::string key = " " + name + "=\"";
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    const std::size_t begin = at + key.size();
    values.push_back(text.substr(begin, text.find('"', begin) - begin));
  }
  return values;
}

// The .h5 holds exactly the snapshots `expected`, group k for snapshot k.
void expect_h5_holds(const std::string& path, const std::vector<Written>& expected) {
  const h5::File file = h5::open_file(path);
  EXPECT_EQ(h5::read_string_attribute(file, "format"), kSnapshotFormat);
  EXPECT_EQ(h5::read_attribute<std::int64_t>(file, "version"), kSnapshotVersion);
  const h5::Group snapshots = h5::open_group(file, "snapshots");
  H5G_info_t info;
  h5::check(H5Gget_info(snapshots, &info), "group info");
  ASSERT_EQ(info.nlinks, expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    SCOPED_TRACE("snapshot " + std::to_string(k));
    const Particles& p = expected[k].particles;
    const std::string g = "snapshots/" + std::to_string(k);
    const h5::Group group = h5::open_group(file, g);
    EXPECT_EQ(h5::read_attribute<std::int64_t>(group, "step"), expected[k].step);
    EXPECT_EQ(h5::read_attribute<double>(group, "time"), expected[k].time);
    // read_vectors and read_array check the shapes (n x 3, n) and types.
    EXPECT_TRUE(same_bits(chute_io::read_vectors(file, g + "/position"), p.position));
    EXPECT_TRUE(same_bits(chute_io::read_vectors(file, g + "/velocity"), p.velocity));
    EXPECT_TRUE(same_bits(h5::read_array<double>(file, g + "/diameter"), p.diameter));
    EXPECT_EQ(h5::read_array<std::int32_t>(file, g + "/id"), p.id);
    const std::vector<std::uint8_t> fixed = h5::read_array<std::uint8_t>(file, g + "/fixed");
    ASSERT_EQ(fixed.size(), p.size());
    for (std::size_t i = 0; i < p.size(); ++i) ASSERT_EQ(fixed[i], p.is_fixed(i) ? 1 : 0) << "particle " << i;
  }
}

// The .xmf is well formed (by xmllint where installed), is a temporal
// collection of one Polyvertex grid per snapshot at the snapshots' times,
// and every DataItem names a dataset of the .h5 with the stated shape.
void expect_xmf_describes(const std::string& xmf, const std::string& h5,
                          const std::vector<Written>& expected) {
  if (std::system("command -v xmllint > /dev/null 2>&1") == 0) {
    EXPECT_EQ(std::system(("xmllint --noout '" + xmf + "'").c_str()), 0) << xmf << " is not well-formed XML";
  }
  const std::string text = read_text(xmf);
  EXPECT_EQ(count(text, "<Xdmf "), 1u);
  EXPECT_EQ(count(text, "CollectionType=\"Temporal\""), 1u);
  EXPECT_EQ(count(text, "<Grid "), expected.size() + 1);
  EXPECT_EQ(count(text, "</Grid>"), expected.size() + 1);
  EXPECT_EQ(count(text, "TopologyType=\"Polyvertex\""), expected.size());
  const std::vector<std::string> times = attribute_values(text, "Value");
  ASSERT_EQ(times.size(), 2 * expected.size());  // Time and the step's Information per grid
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(std::stod(times[2 * k]), expected[k].time) << "Time of grid " << k;
    EXPECT_EQ(std::stoll(times[2 * k + 1]), expected[k].step) << "step of grid " << k;
  }
  for (const char* name : {"position", "velocity", "diameter", "fixed", "id"})
    EXPECT_EQ(count(text, "<Attribute Name=\"" + std::string(name) + "\""), expected.size()) << name;

  const h5::File file = h5::open_file(h5);
  const std::vector<std::string> dims = attribute_values(text, "Dimensions");
  const std::string h5_name = fs::path(h5).filename().string();
  std::size_t items = 0;
  for (std::size_t at = text.find("<DataItem "); at != std::string::npos;
       at = text.find("<DataItem ", at + 1)) {
    const std::size_t begin = text.find('>', at) + 1;
    const std::string reference = text.substr(begin, text.find("</DataItem>", begin) - begin);
    const std::size_t colon = reference.find(':');
    ASSERT_NE(colon, std::string::npos) << reference;
    EXPECT_EQ(reference.substr(0, colon), h5_name) << "relative to the .xmf";
    const std::string path = reference.substr(colon + 1);
    ASSERT_TRUE(h5::exists(file, path)) << path << " is not in " << h5;
    const h5::Dataset dataset(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open " + path);
    const h5::Dataspace space(H5Dget_space(dataset), "space");
    hsize_t shape[2] = {0, 0};
    const int rank = H5Sget_simple_extent_dims(space, shape, nullptr);
    const std::string actual = std::to_string(shape[0]) + (rank == 2 ? " " + std::to_string(shape[1]) : "");
    EXPECT_EQ(dims.at(items), actual) << path;
    ++items;
  }
  EXPECT_EQ(items, 7 * expected.size());  // connectivity, geometry and five attributes (position again)
}

using Snapshot = chute::testing::TempDirTest;

chute::Simulation small_flow() {
  chute::SceneSpec spec;
  spec.length_x = 6.0;
  spec.length_y = 6.0;
  spec.pile_count = 150;
  spec.tilt_deg = 30.0;
  spec.base = chute::BaseKind::monolayer;
  return chute::build_scene(spec);
}

TEST_F(Snapshot, SeriesHoldsTheParticlesAndDescribesThemAsATimeSeries) {
  chute::Simulation sim = small_flow();
  const std::string stem = file("run");
  std::vector<Written> written;
  {
    SnapshotSeries series(stem);
    EXPECT_EQ(series.hdf5_path(), stem + ".h5");
    EXPECT_EQ(series.xdmf_path(), stem + ".xmf");
    for (int k = 0; k < 3; ++k) {
      series.write(sim);
      written.push_back({sim.particles(), sim.step_count(), sim.time()});
      sim.run(777);  // the storage order changes between snapshots (rebuilds)
    }
    EXPECT_EQ(series.size(), 3u);
    series.close();
    EXPECT_THROW(series.write(sim), Error);
  }
  expect_h5_holds(stem + ".h5", written);
  expect_xmf_describes(stem + ".xmf", stem + ".h5", written);
  EXPECT_FALSE(fs::exists(stem + ".xmf.tmp"));
  // Every dataset of a snapshot says its units and what it is.
  const chute_files::h5::File h5 = chute_files::h5::open_file(stem + ".h5");
  for (const char* name : {"position", "velocity", "diameter", "fixed", "id"}) {
    const std::string path = std::string("snapshots/2/") + name;
    const hid_t d = H5Dopen2(h5, path.c_str(), H5P_DEFAULT);
    ASSERT_GE(d, 0) << path;
    EXPECT_FALSE(chute_files::h5::read_string_attribute(d, "units").empty()) << path;
    EXPECT_FALSE(chute_files::h5::read_string_attribute(d, "description").empty()) << path;
    H5Dclose(d);
  }
}

// The flushes are what make a killed writer's files readable: the child
// writes two snapshots and is killed with the file still open.
TEST_F(Snapshot, AKilledWriterLeavesReadableFiles) {
  const chute::Simulation sim = small_flow();
  const std::vector<Written> written = {{sim.particles(), 10, 0.001}, {sim.particles(), 20, 0.002}};
  const std::string stem = file("killed");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // no gtest assertions here: this process never reports
    try {
      SnapshotSeries series(stem);
      for (const Written& w : written) series.write(w.particles, w.step, w.time);
      ::kill(::getpid(), SIGKILL);
    } catch (...) {
    }
    ::_exit(1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the writer failed before it was killed";
  expect_h5_holds(stem + ".h5", written);
  expect_xmf_describes(stem + ".xmf", stem + ".h5", written);
}

TEST_F(Snapshot, RefusesInconsistentParticlesAndAMissingFolder) {
  EXPECT_THROW(SnapshotSeries(file("no/such/run")), Error);
  SnapshotSeries series(file("run"));
  Particles p = small_flow().particles();
  p.id.pop_back();
  EXPECT_THROW(series.write(p, 0, 0.0), Error);
  p.id.push_back(0);
  series.write(p, 5, 0.5);  // a failed write does not block the next one
  EXPECT_EQ(series.size(), 1u);
}

}  // namespace
}  // namespace chute_io
