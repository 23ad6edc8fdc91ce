#include "chute_client/plot.hpp"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "chute_client/errors.hpp"

namespace chute::client {

namespace {

// Debian's interpreter (with python3-matplotlib and -h5py), unless
// CHUTE_PYTHON names another.
std::string environment_or(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? value : fallback;
}

// The Python package: CHUTE_PYTHON_PATH if set; else an installed copy
// beside this program (<prefix>/lib/python3/dist-packages for <prefix>/bin,
// where the package python3-chute-flow and `cmake --install` put it); else
// the source tree's, where this program was built (CHUTE_PYTHON_DIR).
std::string package_dir() {
  if (std::string set = environment_or("CHUTE_PYTHON_PATH", ""); !set.empty()) return set;
  std::error_code ignored;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ignored);
  const std::filesystem::path installed =
      exe.parent_path().parent_path() / "lib" / "python3" / "dist-packages";
  if (!exe.empty() && std::filesystem::exists(installed / "chute" / "plot.py", ignored))
    return installed.string();
  return CHUTE_PYTHON_DIR;
}

// One word for sh -c: single-quoted, with ' written as '\''.
std::string quoted(const std::string& word) {
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

int plot_file(const std::string& path, const std::string& out_dir, std::optional<double> average_from,
              std::ostream& out, std::ostream& err) {
  const std::string python = environment_or("CHUTE_PYTHON", "/usr/bin/python3");
  const std::string package = package_dir();
  const char* inherited = std::getenv("PYTHONPATH");
  std::string python_path = package;
  if (inherited != nullptr && *inherited != '\0') python_path.append(":").append(inherited);
  std::ostringstream command;
  command << "PYTHONPATH=" << quoted(python_path) << " " << quoted(python) << " -m chute.plot "
          << quoted(path);
  if (!out_dir.empty()) command << " -o " << quoted(out_dir);
  if (average_from) command << " --average-from " << *average_from;
  FILE* pipe = ::popen(command.str().c_str(), "r");
  if (pipe == nullptr) {
    err << "chutectl plot: cannot run " << python << "\n";
    return kUnreachable;
  }
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    out.write(buffer.data(), static_cast<std::streamsize>(n));
  const int status = ::pclose(pipe);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 0) return kOk;
  if (code == 1) return kUsage;  // chute.plot could not read the file, and said why on stderr
  err << "chutectl plot: " << python << " -m chute.plot failed (exit " << code
      << "); it needs Debian's python3, python3-matplotlib and python3-h5py, and the Python package chute "
      << "(the package python3-chute-flow, or a copy in " << package << ")\n";
  return kUnreachable;
}

}  // namespace chute::client
