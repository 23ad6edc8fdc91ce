#include "chuted/admission.hpp"

#include <fmt/format.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "chute/memory_estimate.hpp"
#include "chute_mpi/domain_grid.hpp"

namespace chute::server {

// A frame exists as bytes in the run thread (serialised there), in the
// inproc queue to the I/O thread, in the latest-message cache and in the
// stream socket's queue: four copies at most while one is being sent.
constexpr std::int64_t kFrameCopies = 4;

RunNeeds estimate_needs(const scenefile::RunConfig& config, std::int64_t base_particles) {
  const MemoryEstimate m = estimate_memory(config.scene, base_particles);
  const ProfileEstimate p = estimate_profile(config.profile, config.scene);
  RunNeeds n;
  n.simulation_bytes = m.simulation_bytes;
  n.profile_bytes = p.profiler_bytes;
  n.stream_bytes = kFrameCopies * p.frame_bytes;
  n.checkpoint_bytes = m.checkpoint_bytes;
  n.processes = config.processes;
  if (config.processes > 1) {
    // One rank's share: the domain of the grid its job will use (for_ranks),
    // widened by the halo where it is cut, as a pile of that area.
    const SceneSpec& scene = config.scene;
    const PeriodicBox box{scene.length_x, scene.length_y};
    const auto grid = mpi::DomainGrid::for_ranks(box, static_cast<int>(config.processes));
    // The list's cutoff: the largest diameter (mobile or base) and the skin.
    const double halo = std::max(1.0 + scene.polydispersity, scene.base_diameter) + scene.engine.skin;
    const PeriodicBox held = grid.held_region(halo);
    SceneSpec share = scene;
    share.length_x = held.length_x;
    share.length_y = held.length_y;
    share.pile_count = static_cast<std::int64_t>(
        std::ceil(held.area() / box.area() * static_cast<double>(scene.pile_count)));
    n.rank_simulation_bytes = estimate_memory(share).simulation_bytes;
  }
  return n;
}

std::string RunNeeds::dominant_field() const {
  return profile_bytes + stream_bytes > memory_bytes() - profile_bytes - stream_bytes
             ? "start_run.scene.profile.bin_width"
             : "start_run.scene.pile_count";
}

std::string RunNeeds::breakdown() const {
  return fmt::format(
      "{}: particles and pairs {}{}, profile {}, stream {}, checkpoint copies {}",
      format_bytes(memory_bytes()), format_bytes(simulation_bytes),
      processes > 1 ? fmt::format(", {} MPI ranks of {} each", processes, format_bytes(rank_simulation_bytes))
                    : std::string(),
      format_bytes(profile_bytes), format_bytes(stream_bytes),
      format_bytes(kCheckpointCopies * checkpoint_bytes));
}

std::optional<std::string> disk_refusal(const RunNeeds& needs, const std::string& run_dir) {
  // A checkpoint is written beside the previous one before it replaces it.
  const std::int64_t free = free_disk_bytes(run_dir);
  if (free < 0 || free >= 2 * needs.checkpoint_bytes) return std::nullopt;
  return fmt::format(
      "a checkpoint of the run would take about {}, and two must fit while one replaces the other; the run "
      "directory has {} free",
      format_bytes(needs.checkpoint_bytes), format_bytes(free));
}

std::string format_bytes(std::int64_t bytes) {
  static const char* const units[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
  double value = static_cast<double>(bytes);
  std::size_t unit = 0;
  while (value >= 1000.0 && unit + 1 < std::size(units)) {
    value /= 1000.0;
    ++unit;
  }
  return unit == 0 ? fmt::format("{} B", bytes) : fmt::format("{:.3g} {}", value, units[unit]);
}

std::int64_t physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<std::int64_t>(pages) * page : 0;
}

std::int64_t free_disk_bytes(const std::string& path) {
  struct statvfs s {};
  if (::statvfs(path.c_str(), &s) != 0) return -1;
  return static_cast<std::int64_t>(s.f_bavail) * static_cast<std::int64_t>(s.f_frsize);
}

}  // namespace chute::server
