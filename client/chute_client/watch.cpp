#include "chute_client/watch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "chute_client/errors.hpp"
#include "chute_client/stream.hpp"

namespace chute::client {

namespace {
std::string fixed(double v, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}
std::vector<double> to_vector(const google::protobuf::RepeatedField<double>& field) {
  return {field.begin(), field.end()};
}
}  // namespace

std::string bar_chart(const std::string& title, const std::vector<double>& z, const std::vector<double>& values,
                      int width) {
  std::string out = title + "\n";
  const std::size_t n = std::min(z.size(), values.size());
  double lo = 0, hi = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(values[i])) continue;
    lo = std::min(lo, values[i]);
    hi = std::max(hi, values[i]);
  }
  const double span = hi - lo > 0 ? hi - lo : 1;
  for (std::size_t k = n; k-- > 0;) {
    const double v = std::isfinite(values[k]) ? values[k] : 0;
    const int bar = static_cast<int>(std::lround((v - lo) / span * width));
    std::string row(static_cast<std::size_t>(width), ' ');
    std::fill_n(row.begin(), std::clamp(bar, 0, width), '#');
    char zlabel[32];
    std::snprintf(zlabel, sizeof zlabel, "%6.2f", z[k]);
    out += std::string(zlabel) + " |" + row + " " + fixed(values[k], 3) + "\n";
  }
  return out;
}

std::string sparkline(const std::deque<double>& values) {
  static const char* blocks[] = {"\u2581", "\u2582", "\u2583", "\u2584", "\u2585", "\u2586", "\u2587", "\u2588"};
  if (values.empty()) return "";
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  const double span = *hi - *lo > 0 ? *hi - *lo : 1;
  std::string out;
  for (double v : values) out += blocks[std::clamp(static_cast<int>((v - *lo) / span * 7.999), 0, 7)];
  return out;
}

std::string render_watch(const std::string& run_id, const v1::StreamMessage* profile,
                         const std::deque<double>& kinetic, const std::string& state_line) {
  std::string out = "run " + run_id + "  " + state_line + "\n\n";
  if (profile) {
    const v1::ProfileFrame& f = profile->profile();
    out += "profile t = " + fixed(f.start_time(), 2) + " .. " + fixed(f.end_time(), 2) + " tau\n";
    const std::vector<double> z = to_vector(f.z());
    out += bar_chart("v_x [sqrt(g d)] against z [d]", z, to_vector(f.velocity_x()), 40) + "\n";
    out += bar_chart("phi against z [d]", z, to_vector(f.volume_fraction()), 40) + "\n";
  } else {
    out += "(no profile yet)\n\n";
  }
  out += "KE per particle: " + sparkline(kinetic);
  if (!kinetic.empty()) out += "  " + fixed(kinetic.back(), 6);
  return out + "\n";
}

int watch_run(const Session& session, const std::string& run_id) {
  StreamClient stream(*session.context, session.stream, run_id);
  std::optional<v1::StreamMessage> profile;
  std::deque<double> kinetic;
  std::string state_line = "waiting for the stream";
  std::ostream& out = *session.out;
  int code = kOk;
  bool done = false;
  while (!done && !interrupted().load()) {
    std::optional<Received> received = stream.next(std::chrono::milliseconds(200));
    if (!received) continue;
    const v1::StreamMessage& m = received->message;
    state_line = "t = " + fixed(m.header().time(), 2) + " tau, step " + std::to_string(m.header().step());
    if (m.has_profile()) profile = m;
    if (m.has_trace()) {
      kinetic.push_back(m.trace().kinetic_energy_per_particle());
      while (kinetic.size() > 60) kinetic.pop_front();
    }
    if (m.has_status()) {
      const auto event = m.status().event();
      state_line += ", " + v1::RunStatus::Event_Name(event) + ", " + v1::FlowState_Name(m.status().flow_state());
      if (event == v1::RunStatus::FAILED) {
        code = kRunFailed;
        done = true;
      }
      if (event == v1::RunStatus::FINISHED || event == v1::RunStatus::STOPPED) done = true;
    }
    out << "\x1b[H\x1b[2J" << render_watch(run_id, profile ? &*profile : nullptr, kinetic, state_line);
    out.flush();
  }
  return code;
}

}  // namespace chute::client
