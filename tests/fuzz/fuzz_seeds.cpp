// Writes the binary seeds of the fuzz corpora into DIR/<harness>/ (the text
// ones, scenes, protocols and campaigns, are the project's examples, which
// tests/fuzz.sh copies): request frames, an event log, a checkpoint and a
// LAMMPS data file of a small settled pile.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "chute/scene.hpp"
#include "chute_eventlog/event_log.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_io/lammps_data.hpp"
#include "test_server_util.hpp"

namespace fs = std::filesystem;
namespace v1 = chute::v1;

namespace {
void write(const fs::path& path, const std::string& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << bytes;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_seeds DIR\n";
    return 2;
  }
  const fs::path dir = argv[1];
  using namespace server_test;
  write(dir / "fuzz_request_frame" / "start", start_request(tiny_scene(), 2.0).SerializeAsString());
  write(dir / "fuzz_request_frame" / "tilt", tilt_request("run-1", 21.0).SerializeAsString());
  v1::Request status;
  status.mutable_status()->set_run_id("run-1");
  status.mutable_status()->set_latest(true);
  write(dir / "fuzz_request_frame" / "status", status.SerializeAsString());

  fs::create_directories(dir / "fuzz_event_log");
  {
    chute::eventlog::EventLogWriter writer((dir / "fuzz_event_log" / "events.log").string());
    for (int k = 0; k < 3; ++k) {
      v1::EventRecord record;
      *record.mutable_command() = tilt_request("run-1", 20.0 + k);
      record.set_step(1000 * k);
      writer.append(record);
    }
  }

  chute::SceneSpec spec;
  spec.pile_count = 20;
  spec.length_x = 4.0;
  spec.length_y = 4.0;
  const chute::Simulation sim = chute::build_scene(spec);
  fs::create_directories(dir / "fuzz_checkpoint");
  chute_io::write_checkpoint((dir / "fuzz_checkpoint" / "tiny.h5").string(), sim.state(),
                             {"fuzz seed", spec.seed, 0});
  fs::create_directories(dir / "fuzz_lammps_data");
  chute_io::write_lammps_data((dir / "fuzz_lammps_data" / "tiny.data").string(), sim.particles(), sim.box(),
                              "fuzz seed");
  return 0;
}
