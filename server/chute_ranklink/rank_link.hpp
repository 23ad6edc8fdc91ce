#pragma once
// The link between chuted and a run's MPI job (chute-ranks, apps/): the
// run's loop in chuted sends one request at a time over a ZeroMQ PAIR
// socket and waits for the reply; rank 0 of the job receives it, hands it
// to every rank (each request is collective: DomainSimulation), and
// answers. A request is [op][payload], a reply [status][payload], where an
// error's payload is its message. Plain bytes: both ends are one build on
// one kind of machine (chuted starts the chute-ranks beside it), so the
// engine's values travel as they lie in memory, as between the ranks.
#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "chute/depth_profile.hpp"
#include "chute/pile_sample.hpp"
#include "chute/pile_summary.hpp"

namespace chute::ranklink {

enum class Op : std::uint8_t {
  ready = 1,          // the job to chuted, once, when every rank holds the state: ReadyInfo
  step = 2,           // StepRequest -> StepReply
  sample = 4,         // -> PileSample
  checkpoint = 5,     // CheckpointRequest -> nothing (rank 0 writes the file)
  quit = 6,           // -> nothing; then every rank ends
  measure_start = 7,  // MeasureStart -> nothing: the job measures after each step from now on
};
enum class Status : std::uint8_t { ok = 0, error = 1 };

// Appends values as their bytes.
class Writer {
 public:
  template <class T>
  Writer& put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
    return *this;
  }
  Writer& put_string(std::string_view text);
  template <class T>
  Writer& put_vector(const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(static_cast<std::uint64_t>(values.size()));
    bytes_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
    return *this;
  }
  // Eigen's vectors are not trivially copyable, but they are three doubles in a row.
  Writer& put_vectors(const std::vector<Vec3>& values);
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

// Reads them back in the same order; a message that ends early or holds
// more than it should is refused (std::runtime_error naming the link).
class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, take(sizeof(T)), sizeof(T));
    return value;
  }
  std::string get_string();
  template <class T>
  std::vector<T> get_vector() {
    const auto count = get<std::uint64_t>();
    if (count > bytes_.size() / sizeof(T)) fail();
    std::vector<T> values(static_cast<std::size_t>(count));
    std::memcpy(values.data(), take(values.size() * sizeof(T)), values.size() * sizeof(T));
    return values;
  }
  std::vector<Vec3> get_vectors();
  void expect_end() const {
    if (!bytes_.empty()) fail();
  }

 private:
  const char* take(std::size_t n);
  [[noreturn]] static void fail();
  std::string_view bytes_;
};

struct ReadyInfo {
  std::int64_t step = 0;
  std::int32_t ranks = 0;
  std::int32_t domains_x = 0, domains_y = 0;
};

// One step, at this tilt.
struct StepRequest {
  double tilt_deg = 0.0;
};

// What the job measures after each step (chuted's RunMeasurements asks for
// it once): a profile sample when profile.every divides the step (rank 0
// holds the profiler, its bins from the pile's height now), a summary when
// trace_interval does.
struct MeasureStart {
  ProfileSpec profile;
  std::int64_t trace_interval = 100;
};

// After a step request: the step reached, and what its last step measured.
struct StepReply {
  std::int64_t step = 0;
  std::optional<PileSummary> summary;
  std::optional<ProfileFrame> frame;  // a profile window completed
};

struct CheckpointRequest {
  std::string path;
  std::string scene_description;  // chute_io::CheckpointInfo's
  std::uint64_t scene_seed = 0;
};

std::string encode(const PileSample& sample);
PileSample decode_sample(std::string_view bytes);
std::string encode(const StepReply& reply);
StepReply decode_step_reply(std::string_view bytes);
std::string encode(const MeasureStart& start);
MeasureStart decode_measure_start(std::string_view bytes);
std::string encode(const CheckpointRequest& request);
CheckpointRequest decode_checkpoint(std::string_view bytes);

// A request or a reply: the op or status byte, then the payload.
std::string message(Op op, std::string_view payload = {});
std::string reply(Status status, std::string_view payload = {});

}  // namespace chute::ranklink
