#pragma once
// Writes one run's stream to HDF5 as it arrives (layout in client/README.md):
// /profiles/<field> frames x bins, /traces/<field>, /commands, /status,
// /gaps/<kind> (first, last) and /scene. The file is flushed after every
// message, so a recorder killed at any moment leaves a readable file with
// everything up to the last message written.
#include <map>
#include <memory>
#include <string>

#include "chute_client/stream.hpp"

namespace chute::client {

class Recorder {
 public:
  // Creates (truncates) the file. Throws ClientError(kUsage) if it cannot.
  explicit Recorder(const std::string& path);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // The run's id (a root attribute) and its complete Scene as JSON (/scene).
  void set_run(const std::string& run_id, const std::string& scene_json);
  // Appends a message (and the gap before it, if any) and flushes.
  void write(const Received& received);
  // Closes the file, reporting failures.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace chute::client
