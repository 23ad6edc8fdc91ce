#include "chute_io/snapshot.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <set>
#include <sstream>
#include <vector>

#include "chute_files/files.hpp"
#include "chute_files/hdf5_data.hpp"
#include "chute_io/vector_data.hpp"

namespace chute_io {

namespace h5 = chute_files::h5;

namespace {
struct Entry {
  std::string group;  // /snapshots/<k>
  std::int64_t step;
  double time;
  std::size_t count;
};

std::string xml_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// 17 significant digits: the time parses back to the same double.
std::string exact(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

std::string polyvertex_path(std::size_t count) { return "/polyvertex/" + std::to_string(count); }

// One HDF5 reference: `file` is the .h5's name relative to the .xmf (both
// lie in one folder), so the pair can be moved together.
void data_item(std::ostringstream& out, const std::string& dims, const char* number_type, int precision,
               const std::string& file, const std::string& path) {
  out << "          <DataItem Dimensions=\"" << dims << "\" NumberType=\"" << number_type << "\" Precision=\""
      << precision << "\" Format=\"HDF\">" << xml_escape(file) << ':' << xml_escape(path) << "</DataItem>\n";
}

void attribute(std::ostringstream& out, const char* name, const char* kind, const std::string& dims,
               const char* number_type, int precision, const std::string& file, const std::string& path) {
  out << "        <Attribute Name=\"" << name << "\" AttributeType=\"" << kind << "\" Center=\"Node\">\n";
  data_item(out, dims, number_type, precision, file, path);
  out << "        </Attribute>\n";
}

std::string xdmf_text(const std::string& h5_name, const std::vector<Entry>& entries) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n"
      << "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const Entry& e : entries) {
    const std::string n = std::to_string(e.count), n3 = n + " 3";
    out << "      <Grid Name=\"step " << e.step << "\" GridType=\"Uniform\">\n"
        << "        <Time Value=\"" << exact(e.time) << "\"/>\n"
        << "        <Information Name=\"step\" Value=\"" << e.step << "\"/>\n"
        << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
        << "\" NodesPerElement=\"1\">\n";
    data_item(out, n, "Int", 4, h5_name, polyvertex_path(e.count));
    out << "        </Topology>\n        <Geometry GeometryType=\"XYZ\">\n";
    data_item(out, n3, "Float", 8, h5_name, e.group + "/position");
    out << "        </Geometry>\n";
    // The positions again as a field: readers that keep the first step's
    // geometry for the whole series (meshio's) still see every step's.
    attribute(out, "position", "Vector", n3, "Float", 8, h5_name, e.group + "/position");
    attribute(out, "velocity", "Vector", n3, "Float", 8, h5_name, e.group + "/velocity");
    attribute(out, "diameter", "Scalar", n, "Float", 8, h5_name, e.group + "/diameter");
    attribute(out, "fixed", "Scalar", n, "UChar", 1, h5_name, e.group + "/fixed");
    attribute(out, "id", "Scalar", n, "Int", 4, h5_name, e.group + "/id");
    out << "      </Grid>\n";
  }
  out << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  return out.str();
}

void check_particles(const chute::Particles& p) {
  const std::size_t n = p.size();
  if (p.velocity.size() != n || p.diameter.size() != n || p.id.size() != n)
    throw Error("particle arrays of different lengths");
  if (p.fixed_count > n) throw Error("more fixed particles than particles");
}
}  // namespace

struct SnapshotSeries::Impl {
  std::string h5_path, xmf_path, h5_name;
  h5::File file;
  h5::Group snapshots, polyvertex;
  std::vector<Entry> entries;
  std::set<std::size_t> counts_with_polyvertex;
  // Advances on every attempt, so a write that failed half-way leaves its
  // group behind unreferenced instead of blocking the next one.
  std::size_t next_index = 0;

  void write(const chute::Particles& p, std::int64_t step, double time) {
    if (!file.valid()) throw Error("the series is closed");
    check_particles(p);
    const std::size_t n = p.size();
    const std::string name = std::to_string(next_index++);
    const h5::Group group = h5::create_group(snapshots, name);
    h5::write_attribute(group, "step", step);
    h5::write_attribute(group, "time", time);
    write_vectors(group, "position", p.position);
    write_vectors(group, "velocity", p.velocity);
    h5::write_array(group, "diameter", p.diameter);
    std::vector<std::uint8_t> fixed(n, 0);
    std::fill(fixed.begin(), fixed.begin() + static_cast<std::ptrdiff_t>(p.fixed_count), std::uint8_t{1});
    h5::write_array(group, "fixed", fixed);
    h5::write_array(group, "id", p.id);
    h5::describe(group, "position", "d", "particle centres (n x 3), wrapped into the periodic box");
    h5::describe(group, "velocity", "sqrt(g d)", "particle velocities (n x 3)");
    h5::describe(group, "diameter", "d", "particle diameters");
    h5::describe(group, "fixed", "1", "1 for a fixed base particle, 0 for a mobile one");
    h5::describe(group, "id", "1", "particle ids");
    if (!counts_with_polyvertex.contains(n)) {
      std::vector<std::int32_t> index(n);
      std::iota(index.begin(), index.end(), 0);
      h5::write_array(polyvertex, std::to_string(n), index);
      counts_with_polyvertex.insert(n);
    }
    h5::check(H5Fflush(file, H5F_SCOPE_LOCAL), "cannot flush");
    entries.push_back({"/snapshots/" + name, step, time, n});
    chute_files::write_text_file_atomically(xmf_path, xdmf_text(h5_name, entries));
  }
};

SnapshotSeries::SnapshotSeries(const std::string& stem) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.h5_path = stem + ".h5";
  s.xmf_path = stem + ".xmf";
  s.h5_name = std::filesystem::path(s.h5_path).filename().string();
  try {
    s.file = h5::create_file(s.h5_path);
    h5::write_string_attribute(s.file, "format", kSnapshotFormat);
    h5::write_attribute<std::int64_t>(s.file, "version", kSnapshotVersion);
    s.snapshots = h5::create_group(s.file, "snapshots");
    s.polyvertex = h5::create_group(s.file, "polyvertex");
    h5::check(H5Fflush(s.file, H5F_SCOPE_LOCAL), "cannot flush");
    chute_files::write_text_file_atomically(s.xmf_path, xdmf_text(s.h5_name, s.entries));
  } catch (const Error& e) {
    throw Error("creating snapshot series '" + s.h5_path + "': " + e.what());
  }
}

SnapshotSeries::SnapshotSeries(SnapshotSeries&&) noexcept = default;
SnapshotSeries& SnapshotSeries::operator=(SnapshotSeries&&) noexcept = default;
SnapshotSeries::~SnapshotSeries() = default;  // Impl's handles close groups, then the file

void SnapshotSeries::write(const chute::Particles& particles, std::int64_t step, double time) {
  if (!impl_) throw Error("write to a moved-from SnapshotSeries");
  const std::size_t index = impl_->next_index;
  try {
    impl_->write(particles, step, time);
  } catch (const Error& e) {
    throw Error("writing snapshot " + std::to_string(index) + " to '" + impl_->h5_path + "': " + e.what());
  }
}

void SnapshotSeries::write(const chute::Simulation& simulation) {
  write(simulation.particles(), simulation.step_count(), simulation.time());
}

std::size_t SnapshotSeries::size() const { return impl_ ? impl_->entries.size() : 0; }
const std::string& SnapshotSeries::hdf5_path() const { return impl_->h5_path; }
const std::string& SnapshotSeries::xdmf_path() const { return impl_->xmf_path; }

void SnapshotSeries::close() {
  if (!impl_) return;
  impl_->polyvertex = {};
  impl_->snapshots = {};
  impl_->file.close("closing snapshot series '" + impl_->h5_path + "'");
}

}  // namespace chute_io
