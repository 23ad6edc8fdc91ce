#pragma once
// `watch`: a live text view of a run (plain ANSI): v_x and phi against z as
// horizontal bars, the kinetic-energy trace as a sparkline.
#include <deque>
#include <string>
#include <vector>

#include "chute/v1/stream.pb.h"
#include "chute_client/session.hpp"

namespace chute::client {

// One line per bin, top of the pile first: "z |#####      value".
std::string bar_chart(const std::string& title, const std::vector<double>& z, const std::vector<double>& values,
                      int width);
// Block characters scaled between the smallest and largest value.
std::string sparkline(const std::deque<double>& values);
// The whole screen (without the ANSI clear).
std::string render_watch(const std::string& run_id, const v1::StreamMessage* profile,
                         const std::deque<double>& kinetic, const std::string& state_line);

// An exit code; throws ClientError.
int watch_run(const Session& session, const std::string& run_id);

}  // namespace chute::client
