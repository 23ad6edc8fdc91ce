#pragma once
// Writes one run's stream to HDF5 as it arrives (layout in client/README.md):
// /profiles/<field> frames x bins, /traces/<field>, /commands, /status,
// /gaps/<kind> (first, last) and /scene. The file is flushed after every
// message, so a recorder killed at any moment leaves a readable file with
// everything up to the last message written.
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "chute_client/stream.hpp"

namespace chute::client {

class Recorder {
 public:
  // Creates (truncates) the file, or with `append` opens a recording this
  // class made, to continue it. Throws ClientError(kUsage) if it cannot. A
  // new file is made as `<path>.part` and takes its name once its layout
  // and its run are written (set_run), so a recorder killed while making it
  // leaves no half-made file that a continued campaign would try to append to.
  explicit Recorder(const std::string& path, bool append = false);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // The run's id (a root attribute) and its complete Scene as JSON (/scene);
  // a new file is flushed and takes its name.
  void set_run(const std::string& run_id, const std::string& scene_json);
  // Appends a message (and the gap before it, if any) and flushes.
  void write(const Received& received);
  // Per kind: the header of the last message written.
  struct LastMessage {
    std::uint64_t sequence = 0, server_instance = 0;
    std::int64_t step = 0;
  };
  std::map<std::string, LastMessage> last_messages() const;
  // Closes the file, reporting failures.
  void close();

 private:
  void take_name();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string part_path_, path_;  // a new file's name while it is made, and its name
};

}  // namespace chute::client
