#include "chute_files/hdf5_handles.hpp"

#include "chute_files/errors.hpp"

namespace chute_files::h5 {

void quiet_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

void skip_library_teardown() { H5dont_atexit(); }

namespace {
// What the walk collects: the innermost frame says what went wrong (for a
// truncated file, "truncated file: eof = ..."), the outermost which API call
// failed. The frames in between are HDF5's internals.
struct StackSummary {
  std::string innermost;
  std::string outermost;
  unsigned frames = 0;
};

herr_t collect_frame(unsigned n, const H5E_error2_t* error, void* data) {
  auto* summary = static_cast<StackSummary*>(data);
  const std::string text = std::string(error->func_name ? error->func_name : "?") +
                           "(): " + (error->desc ? error->desc : "no description");
  if (n == 0) summary->innermost = text;
  summary->outermost = text;
  summary->frames = n + 1;
  return 0;
}
}  // namespace

void fail(const std::string& what) {
  StackSummary summary;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_frame, &summary);
  H5Eclear2(H5E_DEFAULT);
  std::string reason;
  if (summary.frames == 0)
    reason = "HDF5 reported no reason";
  else if (summary.frames == 1)
    reason = summary.innermost;
  else
    reason = summary.outermost + " <- " + summary.innermost;
  throw Error(what + " (HDF5: " + reason + ")");
}

File create_file(const std::string& path) {
  quiet_errors();
  return File(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "cannot create HDF5 file");
}

File create_in_memory(const std::string& name) {
  quiet_errors();
  const PropertyList access(H5Pcreate(H5P_FILE_ACCESS), "cannot make a file access list for " + name);
  // Grown 4 MiB at a time; backing_store 0: never written to `name`.
  check(H5Pset_fapl_core(access, std::size_t{4} << 20, 0), "cannot choose the in-memory driver for " + name);
  return File(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access),
              "cannot create the in-memory HDF5 file " + name);
}

std::string image_of(hid_t file, const std::string& name) {
  check(H5Fflush(file, H5F_SCOPE_GLOBAL), "cannot flush the in-memory file " + name);
  const ssize_t size = H5Fget_file_image(file, nullptr, 0);
  if (size < 0) fail("cannot size the image of " + name);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(file, bytes.data(), bytes.size()) != size) fail("cannot copy the image of " + name);
  return bytes;
}

File open_file(const std::string& path, bool writable) {
  quiet_errors();
  return File(H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, H5P_DEFAULT),
              "not a readable HDF5 file");
}

Group create_group(hid_t location, const std::string& name) {
  return Group(H5Gcreate2(location, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
               "cannot create group " + name);
}

Group open_group(hid_t location, const std::string& name) {
  if (!exists(location, name)) throw Error("missing group " + name);
  return Group(H5Gopen2(location, name.c_str(), H5P_DEFAULT), "cannot open group " + name);
}

bool exists(hid_t location, const std::string& path) {
  // H5Lexists("a/b/c") fails (rather than saying no) when "a" is missing.
  std::size_t start = path.starts_with('/') ? 1 : 0;
  while (start < path.size()) {
    std::size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    const std::string prefix = path.substr(0, end);
    const htri_t found = H5Lexists(location, prefix.c_str(), H5P_DEFAULT);
    if (found < 0) fail("cannot look up " + prefix);
    if (found == 0) return false;
    start = end + 1;
  }
  return true;
}

}  // namespace chute_files::h5
