#pragma once
// `watch`: a live text view of a run (plain ANSI) that redraws in place and
// fits an 80 x 24 terminal: a header (run, step, time, tilt, flow state),
// v_x and phi against z side by side as horizontal bars up to the pile's
// top, and the kinetic-energy trace as a sparkline.
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "chute/v1/stream.pb.h"
#include "chute_client/session.hpp"

namespace chute::client {

inline constexpr int kWatchColumns = 80;
inline constexpr int kWatchLines = 24;
inline constexpr int kWatchProfileRows = 16;
inline constexpr std::size_t kWatchSparkline = 48;  // kinetic-energy samples shown

struct WatchHeader {
  std::string run_id;
  std::int64_t step = 0;
  double time = 0;                 // [tau]
  std::optional<double> tilt_deg;  // unknown until the run's status or a tilt command says
  std::string flow_state = "UNSPECIFIED";
  std::string event;  // the latest status event, if any
};

// The profile's bins up to the pile's top (the highest bin with phi above
// 0.05, and one more), grouped into at most `rows` rows of equal bin
// counts: each row the group's mean z, v_x and phi.
struct ProfileRows {
  std::vector<double> z, v_x, phi;
  int bins_per_row = 1;
};
ProfileRows fit_rows(const v1::ProfileFrame& frame, int rows);

// Block characters scaled between the smallest and largest value.
std::string sparkline(const std::deque<double>& values);
// The whole screen (without the ANSI home-and-clear): at most kWatchLines
// lines of at most kWatchColumns columns.
std::string render_watch(const WatchHeader& header, const v1::StreamMessage* profile,
                         const std::deque<double>& kinetic);

// An exit code; throws ClientError.
int watch_run(const Session& session, const std::string& run_id);

}  // namespace chute::client
