#pragma once
// Helpers of the server suites that need no transport: a tiny scene, a
// temporary folder, the requests the suites send, and eventually().
#include <chrono>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <thread>

#include "chute/v1/commands.pb.h"

namespace server_test {

using namespace std::chrono_literals;
namespace v1 = chute::v1;

// Fast: 300 particles on a monolayer, short preparation.
inline v1::Scene tiny_scene() {
  v1::Scene s;
  s.set_preset("standard");
  s.set_pile_count(300);
  s.set_length_x(8.0);
  s.set_length_y(6.0);
  s.set_base(v1::Scene::MONOLAYER);
  s.mutable_preparation()->set_settle_time(0.5);
  s.mutable_preparation()->set_relax_time(0.1);
  s.mutable_profile()->set_window(500);
  s.mutable_profile()->set_every(50);
  s.set_checkpoint_interval(2000);
  return s;
}

inline std::filesystem::path temp_dir(const std::string& name) {
  std::random_device rd;
  auto p = std::filesystem::temp_directory_path() / (name + "-" + std::to_string(rd()));
  std::filesystem::create_directories(p);
  return p;
}

// Polls f every 20 ms until it holds or the timeout passes.
template <class F>
bool eventually(F&& f, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (f()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

inline v1::Request start_request(const v1::Scene& scene, std::optional<double> run_time = std::nullopt) {
  v1::Request r;
  *r.mutable_start_run()->mutable_scene() = scene;
  if (run_time) r.mutable_start_run()->set_run_time(*run_time);
  return r;
}

inline v1::Request tilt_request(const std::string& run_id, double tilt) {
  v1::Request r;
  r.mutable_set_tilt()->set_run_id(run_id);
  r.mutable_set_tilt()->set_tilt_deg(tilt);
  return r;
}

}  // namespace server_test
