#include "chute_client/watch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "chute_client/command_client.hpp"
#include "chute_client/errors.hpp"
#include "chute_client/requests.hpp"
#include "chute_client/stream.hpp"

namespace chute::client {

namespace {

std::string format(const char* pattern, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, v);
  return buffer;
}

// `width` columns: '#' for the value's share of [0, top], spaces after.
std::string bar(double value, double top, int width) {
  const double share = top > 0 && std::isfinite(value) ? std::clamp(value / top, 0.0, 1.0) : 0.0;
  const auto filled = static_cast<std::size_t>(std::lround(share * width));
  return std::string(filled, '#') + std::string(static_cast<std::size_t>(width) - filled, ' ');
}

}  // namespace

ProfileRows fit_rows(const v1::ProfileFrame& frame, int rows) {
  const int n = std::min({frame.z_size(), frame.velocity_x_size(), frame.volume_fraction_size()});
  int top = -1;
  for (int i = 0; i < n; ++i)
    if (frame.volume_fraction(i) > 0.05) top = i;
  const int count = std::min(n, top + 2);  // the pile and one bin above it
  ProfileRows out;
  if (count <= 0) return out;
  out.bins_per_row = (count + rows - 1) / rows;
  for (int start = 0; start < count; start += out.bins_per_row) {
    const int end = std::min(count, start + out.bins_per_row);
    double z = 0, v = 0, phi = 0;
    for (int i = start; i < end; ++i) {
      z += frame.z(i);
      v += std::isfinite(frame.velocity_x(i)) ? frame.velocity_x(i) : 0.0;
      phi += frame.volume_fraction(i);
    }
    const double k = end - start;
    out.z.push_back(z / k);
    out.v_x.push_back(v / k);
    out.phi.push_back(phi / k);
  }
  return out;
}

std::string sparkline(const std::deque<double>& values) {
  static const char* blocks[] = {"\u2581", "\u2582", "\u2583", "\u2584",
                                 "\u2585", "\u2586", "\u2587", "\u2588"};
  if (values.empty()) return "";
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  const double span = *hi - *lo > 0 ? *hi - *lo : 1;
  std::string out;
  for (double v : values) out += blocks[std::clamp(static_cast<int>((v - *lo) / span * 7.999), 0, 7)];
  return out;
}

std::string render_watch(const WatchHeader& h, const v1::StreamMessage* profile,
                         const std::deque<double>& kinetic) {
  constexpr int kBar = 24;
  std::string run = h.run_id.size() > 20 ? h.run_id.substr(0, 19) + "~" : h.run_id;
  std::string out = "run " + run + "  step " + std::to_string(h.step) + "  t " + format("%.2f", h.time) +
                    " tau  tilt " + (h.tilt_deg ? format("%g", *h.tilt_deg) + " deg" : std::string("?")) +
                    "  " + h.flow_state;
  if (!h.event.empty() && out.size() + h.event.size() + 2 <= kWatchColumns) out += "  " + h.event;
  out = out.substr(0, kWatchColumns) + "\n\n";
  if (profile == nullptr) return out + "(no profile yet)\n\nKE per particle: " + sparkline(kinetic) + "\n";
  const v1::ProfileFrame& f = profile->profile();
  const ProfileRows rows = fit_rows(f, kWatchProfileRows);
  double v_top = 0, phi_top = 0;
  for (std::size_t i = 0; i < rows.z.size(); ++i) {
    v_top = std::max(v_top, rows.v_x[i]);
    phi_top = std::max(phi_top, rows.phi[i]);
  }
  out += "profile " + format("%.2f", f.start_time()) + " .. " + format("%.2f", f.end_time()) + " tau, " +
         std::to_string(rows.bins_per_row) + " bin(s) a row, up to the pile's top\n";
  out += "  z [d] | v_x [sqrt(g d)]                 | phi\n";
  for (std::size_t k = rows.z.size(); k-- > 0;) {
    out += format("%7.2f", rows.z[k]) + " |" + bar(rows.v_x[k], v_top, kBar) + format(" %6.3f", rows.v_x[k]) +
           " |" + bar(rows.phi[k], phi_top, kBar) + format(" %5.3f", rows.phi[k]) + "\n";
  }
  out += "\nKE per particle: " + sparkline(kinetic);
  if (!kinetic.empty()) out += format("  %.4g", kinetic.back());
  return out + "\n";
}

int watch_run(const Session& session, const std::string& run_id) {
  WatchHeader header;
  header.run_id = run_id;
  StreamClient stream(*session.context, session.stream, run_id, session.curve);
  {  // The tilt and state to start from; the stream's commands and statuses update them.
    CommandClient commands(*session.context, session.commands, session.timeout(), session.curve);
    (void)stream.wait_welcome(join_wait(session));
    const v1::Reply reply = commands.call_ok(status_with_latest_request(run_id));
    if (reply.runs_size() > 0) {
      header.tilt_deg = reply.runs(0).tilt_deg();
      header.step = reply.runs(0).step();
      header.time = reply.runs(0).time();
      const v1::RunInfo& info = reply.runs(0);
      header.flow_state =
          flow_state_text(info.flow_state(), info.flow_window_tau(), info.flow_trend_window_tau());
    }
    stream.take_latest(reply);
  }
  std::optional<v1::StreamMessage> profile;
  std::deque<double> kinetic;
  std::ostream& out = *session.out;
  int code = kOk;
  bool done = false;
  while (!done && !interrupted().load()) {
    std::optional<Received> received = stream.next(std::chrono::milliseconds(200));
    if (!received) continue;
    const v1::StreamMessage& m = received->message;
    header.step = m.header().step();
    header.time = m.header().time();
    if (m.has_profile()) profile = m;
    if (m.has_trace()) {
      // The tilt the run applied at the sample's step, ramps included.
      if (m.trace().has_tilt_deg()) header.tilt_deg = m.trace().tilt_deg();
      kinetic.push_back(m.trace().kinetic_energy_per_particle());
      while (kinetic.size() > kWatchSparkline) kinetic.pop_front();
    }
    if (m.has_applied_command() && m.applied_command().command().has_set_tilt()) {
      const auto& tilt = m.applied_command().command().set_tilt();
      // A ramp moves the tilt over time (the traces say where it is): say where it goes.
      if (!tilt.has_ramp_rate_deg_per_tau())
        header.tilt_deg = tilt.tilt_deg();
      else
        header.event = "ramp to " + format("%g", tilt.tilt_deg()) + " deg";
    }
    if (m.has_status()) {
      const auto event = m.status().event();
      const v1::RunStatus& s = m.status();
      header.flow_state = flow_state_text(s.flow_state(), s.flow_window_tau(), s.flow_trend_window_tau());
      // A change of flow state shows as the state itself, already in the header.
      header.event = event == v1::RunStatus::FLOW_STATE ? std::string() : v1::RunStatus::Event_Name(event);
      if (event == v1::RunStatus::FAILED) {
        code = kRunFailed;
        done = true;
      }
      if (event == v1::RunStatus::FINISHED || event == v1::RunStatus::STOPPED) done = true;
    }
    // Home and clear, then the screen: it redraws in place.
    out << "\x1b[H\x1b[2J" << render_watch(header, profile ? &*profile : nullptr, kinetic);
    out.flush();
  }
  return code;
}

}  // namespace chute::client
