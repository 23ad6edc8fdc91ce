#pragma once
// How chute_files and chute_io refuse. Every failure of the HDF5 library or of the file
// system becomes an exception with a message that says what was being done
// to which file; nothing is printed to stderr.
#include <stdexcept>
#include <string>

namespace chute_files {

// Writing or reading failed (a directory that does not exist, a full disk,
// an HDF5 call that failed). The message names the file.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file that exists but is not one this library can read back: not HDF5,
// truncated, another format, a newer version, a missing or inconsistent
// dataset, a non-finite value. `file()` is the path that was read.
class FormatError : public Error {
 public:
  FormatError(std::string file, const std::string& problem)
      : Error("cannot read '" + file + "': " + problem), file_(std::move(file)) {}
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

}  // namespace chute_files
