#pragma once
// RAII for HDF5 identifiers: each handle closes its object when it goes out
// of scope, so no identifier leaks when an exception unwinds (a leaked file
// identifier keeps the file open and, with HDF5's file locking, locked).
//
// Public part of chute_files, for whoever writes HDF5 files (chute_io, the
// client's recorder, the tests); it includes hdf5.h. Every handle is constructed from the return value of an
// HDF5 call and a description of what the call did; a negative identifier
// throws chute_files::Error with that description and HDF5's own reason.
#include <hdf5.h>

#include <string>
#include <utility>

namespace chute_files::h5 {

// Switches HDF5's automatic printing of its error stack off (for the calling
// thread: a thread-safe HDF5 build, as Debian's is, keeps one per thread).
// Called on every file open and create, so every thread that uses chute_io
// is covered. Failures are reported by the exceptions instead.
void quiet_errors();

// Tells HDF5 not to tear itself down at exit. After a write that failed
// for a full disk inside H5Fcreate, HDF5 1.10 keeps internal memory it
// cannot free, and its exit handler then loops ("infinite loop closing
// library") and may crash. A long-lived process whose own handles are all
// closed before it returns (chuted) calls this first; the system frees
// what is left, and every file was closed, and so flushed, before.
void skip_library_teardown();

// Throws Error("<what>: <HDF5's reason>"), the reason read from (and then
// cleared off) the calling thread's HDF5 error stack.
[[noreturn]] void fail(const std::string& what);

// For calls that return herr_t or htri_t: negative is failure.
inline void check(herr_t status, const std::string& what) {
  if (status < 0) fail(what);
}

template <herr_t (*Close)(hid_t)>
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, const std::string& what) : id_(id) {
    if (id_ < 0) fail(what);
  }
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, H5I_INVALID_HID)) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }

  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }  // passes straight to the C API
  bool valid() const { return id_ >= 0; }

  // Closes now and throws if closing fails. A destructor cannot report, and
  // for a file the close is where the last metadata reach the disk, so a
  // writer closes its file explicitly before it declares success.
  void close(const std::string& what) {
    const hid_t id = std::exchange(id_, H5I_INVALID_HID);
    if (id >= 0) check(Close(id), what);
  }

 private:
  void reset() noexcept {
    if (id_ >= 0) Close(id_);  // the status is lost here; see close()
    id_ = H5I_INVALID_HID;
  }
  hid_t id_ = H5I_INVALID_HID;
};

using File = Handle<H5Fclose>;
using Group = Handle<H5Gclose>;
using Dataset = Handle<H5Dclose>;
using Dataspace = Handle<H5Sclose>;
using Attribute = Handle<H5Aclose>;
using Datatype = Handle<H5Tclose>;
using PropertyList = Handle<H5Pclose>;

// Files. create_file truncates an existing file; open_file opens read-only
// unless `writable`.
File create_file(const std::string& path);
File open_file(const std::string& path, bool writable = false);

// A file held in memory (HDF5's core driver, nothing written to disk) and
// its bytes, for a writer that puts them on the disk itself
// (write_file_atomically). HDF5 1.10.8 cannot close a file whose flush
// failed: each checkpoint that met a full disk kept about 0.7 MB of its
// metadata cache for good (LeakSanitizer, RELIABILITY.md), and a server
// retrying every 5 s would grow without bound. In memory, HDF5 never meets
// the disk's errors.
File create_in_memory(const std::string& name);
std::string image_of(hid_t file, const std::string& name);

Group create_group(hid_t location, const std::string& name);
Group open_group(hid_t location, const std::string& name);

// Whether `path` (relative to `location`, or absolute from the file's root)
// names an object. Walks the path one link at a time, as H5Lexists requires.
bool exists(hid_t location, const std::string& path);

}  // namespace chute_files::h5
