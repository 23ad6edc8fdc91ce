#include "chute_files/files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <system_error>

#include "chute_files/errors.hpp"

namespace chute_files {

namespace {
[[noreturn]] void fail_errno(const std::string& what, int error) {
  throw Error(what + ": " + std::generic_category().message(error));
}

void sync(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) fail_errno("cannot open '" + path + "' to sync it", errno);
  const int status = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  // Some file systems cannot sync a directory (EINVAL): the rename is done
  // and as durable as that file system makes it.
  if (status != 0 && !(directory && error == EINVAL)) fail_errno("cannot sync '" + path + "' to disk", error);
}
}  // namespace

std::string temporary_name(const std::string& path) { return path + ".tmp"; }

void commit_file(const std::string& temporary, const std::string& path) {
  sync(temporary, false);
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) throw Error("cannot rename '" + temporary + "' to '" + path + "': " + error.message());
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  sync(parent.empty() ? std::string(".") : parent.string(), true);
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  const std::string temporary = temporary_name(path);
  try {
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) fail_errno("cannot create '" + temporary + "'", errno);
    while (!bytes.empty()) {
      const ssize_t written = ::write(fd, bytes.data(), bytes.size());
      if (written < 0 && errno == EINTR) continue;
      if (written <= 0) {
        const int error = written < 0 ? errno : ENOSPC;
        ::close(fd);
        fail_errno("cannot write '" + temporary + "'", error);
      }
      bytes.remove_prefix(static_cast<std::size_t>(written));
    }
    if (::close(fd) != 0) fail_errno("cannot write '" + temporary + "'", errno);
    commit_file(temporary, path);
  } catch (...) {
    discard_file(temporary);
    throw;
  }
}

void discard_file(const std::string& path) noexcept {
  std::error_code ignored;
  std::filesystem::remove(path, ignored);
}

}  // namespace chute_files
