#pragma once
// Replacing a file so that a crash never leaves a half-written one under the
// real name: write to a temporary name, push it to the disk, rename it over
// the real name (atomic on POSIX), push the directory entry to the disk.
#include <string>
#include <string_view>

namespace chute_files {

// The temporary name a file is written under before commit_file: path + ".tmp".
std::string temporary_name(const std::string& path);

// fsyncs `temporary`, renames it to `path` and fsyncs the directory.
// Throws Error naming the file and the system's reason.
void commit_file(const std::string& temporary, const std::string& path);

// Writes `bytes` to temporary_name(path) and commits it over `path`; an
// error names the file and the system's reason (a full disk, a size limit).
void write_file_atomically(const std::string& path, std::string_view bytes);
inline void write_text_file_atomically(const std::string& path, const std::string& text) {
  write_file_atomically(path, text);
}

// Removes a leftover temporary after a failure; never throws.
void discard_file(const std::string& path) noexcept;

}  // namespace chute_files
