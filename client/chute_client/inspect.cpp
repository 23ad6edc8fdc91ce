#include "chute_client/inspect.hpp"

#include <hdf5.h>

#include <vector>

#include "chute_client/errors.hpp"
#include "chute_client/series.hpp"
#include "chute_files/file_formats.hpp"
#include "chute_files/hdf5_data.hpp"

namespace chute::client {

namespace {

namespace h5 = chute_files::h5;

hsize_t rows(hid_t file, const std::string& path) {
  if (!h5::exists(file, path)) return 0;
  const h5::Dataset d(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "cannot open " + path);
  const h5::Dataspace space(H5Dget_space(d), "cannot read the shape of " + path);
  hsize_t dims[2] = {0, 0};
  H5Sget_simple_extent_dims(space, dims, nullptr);
  return dims[0];
}

std::string attribute_or(hid_t object, const char* name, const std::string& fallback) {
  return H5Aexists(object, name) > 0 ? h5::read_string_attribute(object, name) : fallback;
}

void recording(hid_t file, std::ostream& out) {
  out << "recording of " << attribute_or(file, "run_id", "?") << " (format version "
      << (H5Aexists(file, "format_version") > 0
              ? std::to_string(h5::read_attribute<std::int64_t>(file, "format_version"))
              : std::string("1"))
      << ", written by chute " << attribute_or(file, "project_version", "?") << ", created "
      << attribute_or(file, "created", "?") << ")\n";
  // A row counts when every dataset of its group has it (see complete_rows).
  const auto complete = [&](const char* group) {
    return h5::exists(file, group) ? complete_rows(h5::open_group(file, group)) : std::size_t{0};
  };
  const auto rows_and_steps = [&](const char* group) {
    const std::size_t n = complete(group);
    if (n == 0) return std::string("0");
    const std::vector<std::int64_t> s = h5::read_array<std::int64_t>(file, std::string(group) + "/step");
    return std::to_string(n) + "  steps " + std::to_string(s.front()) + " to " + std::to_string(s.at(n - 1));
  };
  out << "  profile frames:  " << rows_and_steps("profiles") << "\n";
  out << "  trace samples:   " << rows_and_steps("traces") << "\n";
  out << "  commands:        " << complete("commands") << "\n";
  out << "  status events:   " << complete("status") << "\n";
  // /gaps/<kind>: n x 2 (first, last) sequence numbers that never arrived.
  std::uint64_t ranges = 0, missed = 0;
  for (const char* kind : {"profile", "trace", "status", "command"}) {
    const std::string path = std::string("gaps/") + kind;
    const hsize_t n = rows(file, path);
    if (n == 0) continue;
    std::vector<std::uint64_t> pairs(2 * n);
    const h5::Dataset d(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "cannot open " + path);
    h5::check(H5Dread(d, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, pairs.data()),
              "cannot read " + path);
    for (hsize_t i = 0; i < n; ++i) missed += pairs[2 * i + 1] - pairs[2 * i] + 1;
    ranges += n;
  }
  out << "  messages missed: " << missed
      << (ranges ? " in " + std::to_string(ranges) + " gap(s), see /gaps" : "") << "\n";
}

// From the attributes and shapes of the layout chute_io/checkpoint.hpp
// documents, so that inspecting needs no engine (chute-run's --read-checkpoint
// and the server validate the whole state when they restore it).
void checkpoint(hid_t file, std::ostream& out) {
  const auto step = h5::read_attribute<std::int64_t>(file, "step");
  const h5::Group parameters = h5::open_group(file, "parameters");
  const h5::Group box = h5::open_group(file, "box");
  const h5::Group particles = h5::open_group(file, "particles");
  const auto time_step = h5::read_attribute<double>(parameters, "time_step");
  const auto fixed = h5::read_attribute<std::uint64_t>(particles, "fixed_count");
  const hsize_t all = rows(file, "particles/id");
  out << "checkpoint at step " << step << " (t = " << static_cast<double>(step) * time_step << " tau), tilt "
      << h5::read_attribute<double>(file, "tilt_deg") << " deg\n"
      << "  particles:  " << (all >= fixed ? all - fixed : 0) << " mobile, " << fixed << " fixed\n"
      << "  box:        " << h5::read_attribute<double>(box, "length_x") << " x "
      << h5::read_attribute<double>(box, "length_y") << " d\n"
      << "  contacts:   " << rows(file, "contacts/id_first") << " with a tangential history\n"
      << "  time step:  " << time_step << " tau, k_n " << h5::read_attribute<double>(parameters, "k_n")
      << ", mu " << h5::read_attribute<double>(parameters, "mu") << "\n";
}

void snapshots(hid_t file, std::ostream& out) {
  hsize_t count = 0;
  if (h5::exists(file, "snapshots")) {
    const h5::Group g = h5::open_group(file, "snapshots");
    H5G_info_t info;
    h5::check(H5Gget_info(g, &info), "cannot read /snapshots");
    count = info.nlinks;
  }
  out << "snapshot series: " << count << " snapshot(s) (open the .xmf beside it in ParaView)\n";
}

}  // namespace

int inspect_file(const std::string& path, std::ostream& out, std::ostream& err) {
  try {
    const h5::File file = h5::open_file(path);
    const std::string format = attribute_or(file, "format", "");
    if (format == chute_files::kRecordingFormat || (format.empty() && h5::exists(file, "traces"))) {
      recording(file, out);
    } else if (format == chute_files::kCheckpointFormat) {
      checkpoint(file, out);
    } else if (format == chute_files::kSnapshotFormat) {
      snapshots(file, out);
    } else {
      err << "chutectl: " << path << ": not a recording, checkpoint or snapshot series (format '" << format
          << "')\n";
      return kUsage;
    }
  } catch (const std::exception& e) {
    err << "chutectl: " << path << ": " << e.what() << "\n";
    return kUsage;
  }
  return kOk;
}

}  // namespace chute::client
