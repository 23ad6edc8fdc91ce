// chute-ranks: one chuted run shared among the ranks of an MPI job. chuted
// starts it with mpirun (server/chuted/rank_job.hpp) and drives it over the
// rank link (server/chute_ranklink/rank_link.hpp): rank 0 connects to
// chuted, takes each request, hands it to every rank, and answers once
// every rank has done its part. The run is chute::mpi::DomainSimulation,
// started from the checkpoint file chuted wrote: the same bits as the run
// in chuted's own process, for any number of ranks and threads.
//
//   mpirun -np K chute-ranks --link tcp://127.0.0.1:PORT --state FILE [--domains KxM] [--threads T]
//
// Every rank reads FILE (on a cluster, from a file system they share). Not
// meant to be started by hand.
#include <mpi.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include <signal.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdio>
#include <optional>
#include <string>
#include <zmq.hpp>

#include "chute/depth_profile.hpp"
#include "chute_io/checkpoint.hpp"
#include "chute_mpi/domain_simulation.hpp"
#include "chute_mpi/peer_failure.hpp"
#include "chute_ranklink/rank_link.hpp"

namespace {

using chute::mpi::DomainGrid;
using chute::mpi::DomainSimulation;
namespace link = chute::ranklink;

struct Options {
  std::string link, state, domains;
  int threads = 1;
  int watch_pid = 0;  // chuted's, on rank 0's host
};

// Whether a message waits on `socket`, within `wait`.
bool request_ready(zmq::socket_t& socket, std::chrono::milliseconds wait) {
  zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
  return zmq::poll(&item, 1, wait) > 0;
}

// Whether any rank failed, and on rank 0 why: the message of the lowest
// rank that failed of its own (the others only saw PeerFailure).
struct Outcome {
  bool failed = false;
  std::string why;
};
Outcome settle(MPI_Comm comm, int rank, bool failed, bool own, const std::string& why) {
  int any = failed ? 1 : 0;
  MPI_Allreduce(MPI_IN_PLACE, &any, 1, MPI_INT, MPI_MAX, comm);
  int speaker = failed && own ? rank : INT_MAX;
  MPI_Allreduce(MPI_IN_PLACE, &speaker, 1, MPI_INT, MPI_MIN, comm);
  Outcome o{any != 0, rank == 0 ? why : std::string()};
  if (speaker != INT_MAX && speaker != 0) {
    if (rank == speaker) {
      MPI_Send(why.data(), static_cast<int>(why.size()), MPI_CHAR, 0, 1, comm);
    } else if (rank == 0) {
      MPI_Status status;
      MPI_Probe(speaker, 1, comm, &status);
      int count = 0;
      MPI_Get_count(&status, MPI_CHAR, &count);
      o.why.assign(static_cast<std::size_t>(count), '\0');
      MPI_Recv(o.why.data(), count, MPI_CHAR, speaker, 1, comm, MPI_STATUS_IGNORE);
    }
  }
  if (o.failed && o.why.empty()) o.why = "a rank failed without saying why";
  return o;
}

// Runs `work` on every rank and settles its outcome.
template <class F>
Outcome attempt(MPI_Comm comm, int rank, F&& work) {
  try {
    work();
  } catch (const chute::mpi::PeerFailure&) {
    return settle(comm, rank, true, false, "");
  } catch (const std::exception& e) {
    return settle(comm, rank, true, true, e.what());
  }
  return settle(comm, rank, false, false, "");
}

// Rank 0's request, on every rank.
std::string broadcast(MPI_Comm comm, std::string bytes) {
  auto size = static_cast<long long>(bytes.size());
  MPI_Bcast(&size, 1, MPI_LONG_LONG, 0, comm);
  bytes.resize(static_cast<std::size_t>(size));
  MPI_Bcast(bytes.data(), static_cast<int>(size), MPI_CHAR, 0, comm);
  return bytes;
}

int serve(const Options& o) {
  MPI_Comm world = MPI_COMM_WORLD;
  int rank = 0, ranks = 1;
  MPI_Comm_rank(world, &rank);
  MPI_Comm_size(world, &ranks);
#ifdef _OPENMP
  omp_set_num_threads(o.threads);
#endif
  zmq::context_t context(rank == 0 ? 1 : 0);
  zmq::socket_t socket;
  if (rank == 0) {
    socket = zmq::socket_t(context, zmq::socket_type::pair);
    socket.set(zmq::sockopt::linger, 1000);
    socket.connect(o.link);
  }
  const auto answer = [&](link::Status status, std::string_view payload) {
    if (rank == 0) socket.send(zmq::buffer(link::reply(status, payload)), zmq::send_flags::none);
  };
  std::optional<chute_io::CheckpointContents> start;
  Outcome read = attempt(world, rank, [&] { start.emplace(chute_io::read_checkpoint(o.state)); });
  std::optional<DomainSimulation> sim;
  if (!read.failed)
    read = attempt(world, rank, [&] {
      const chute::PeriodicBox& box = start->state.box;
      const DomainGrid grid =
          o.domains.empty() ? DomainGrid::for_ranks(box, ranks) : DomainGrid::parse(box, o.domains);
      sim.emplace(world, start->state, grid);
    });
  start.reset();
  if (read.failed) {
    answer(link::Status::error, read.why);
    return 1;
  }
  // What the run measures after each step, once chuted asks (measure_start).
  std::int64_t profile_every = 0, trace_interval = 0;
  std::optional<chute::DepthProfiler> profiler;  // rank 0's
  link::ReadyInfo ready{sim->step_count(), ranks, sim->grid().count_x(), sim->grid().count_y()};
  answer(link::Status::ok, link::Writer().put(ready).take());
  for (;;) {
    std::string request;
    if (rank == 0) {
      // chuted gone (killed -9, its SIGTERM to mpirun lost): end the job
      // rather than wait on a link nobody will write to again.
      zmq::message_t m;
      while (!request_ready(socket, std::chrono::seconds(1)))
        if (o.watch_pid > 0 && ::kill(o.watch_pid, 0) != 0 && errno == ESRCH) {
          std::fprintf(stderr, "chute-ranks: chuted (pid %d) is gone; ending the job\n", o.watch_pid);
          MPI_Abort(world, 1);
        }
      if (!socket.recv(m)) continue;
      request = m.to_string();
    }
    request = broadcast(world, std::move(request));
    if (request.empty()) continue;
    const auto op = static_cast<link::Op>(request[0]);
    const std::string_view payload = std::string_view(request).substr(1);
    std::string reply;
    const Outcome done = attempt(world, rank, [&] {
      switch (op) {
        case link::Op::step: {
          link::Reader r(payload);
          const auto s = r.get<link::StepRequest>();
          r.expect_end();
          sim->set_tilt_deg(s.tilt_deg);
          sim->step();
          link::StepReply out;
          out.step = sim->step_count();
          if (profile_every > 0 && out.step % profile_every == 0) {
            const chute::PileSample sample = sim->pile_sample(0);
            // Rank 0's alone: every rank learns whether it failed before the next collective.
            chute::mpi::together(world, [&] {
              if (rank != 0) return;
              profiler->sample(sample);
              if (profiler->frame_ready()) out.frame = profiler->take_frame();
            });
          }
          if (trace_interval > 0 && out.step % trace_interval == 0) out.summary = sim->summary();
          reply = link::encode(out);
          break;
        }
        case link::Op::measure_start: {
          const link::MeasureStart m = link::decode_measure_start(payload);
          // The bins from the pile's height now, as chute::DepthProfiler(spec, sim) takes them.
          const double height = m.profile.height > 0.0 ? 0.0 : sim->summary().height;
          chute::mpi::together(world, [&] {
            if (rank == 0) profiler.emplace(m.profile, height, sim->box().area());
          });
          profile_every = m.profile.every;
          trace_interval = m.trace_interval;
          break;
        }
        case link::Op::sample: {
          const chute::PileSample sample = sim->pile_sample(0);
          if (rank == 0) reply = link::encode(sample);
          break;
        }
        case link::Op::checkpoint: {
          const link::CheckpointRequest c = link::decode_checkpoint(payload);
          const chute::SimulationState state = sim->state(0);
          if (rank == 0) chute_io::write_checkpoint(c.path, state, {c.scene_description, c.scene_seed, 0});
          break;
        }
        case link::Op::quit:
          break;
        default:
          throw std::runtime_error("the rank link: unknown request " + std::to_string(request[0]));
      }
    });
    answer(done.failed ? link::Status::error : link::Status::ok, done.failed ? done.why : reply);
    if (op == link::Op::quit) return 0;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"one chuted run shared among the ranks of an MPI job (started by chuted)"};
  Options o;
  app.add_option("--link", o.link, "chuted's end of the rank link")->required();
  app.add_option("--state", o.state, "the checkpoint to start from")->required()->check(CLI::ExistingFile);
  app.add_option("--domains", o.domains, "the grid of domains KxM (default: the one cutting the least)");
  app.add_option("--threads", o.threads, "OpenMP threads per rank")->check(CLI::Range(1, 1024));
  app.add_option("--watch-pid", o.watch_pid,
                 "end the job when this process (chuted, on rank 0's host) is gone");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  MPI_Init(&argc, &argv);
  int code = 1;
  try {
    code = serve(o);
  } catch (const std::exception& e) {  // the link itself failed: nothing can be told to chuted
    std::fprintf(stderr, "chute-ranks: %s\n", e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return code;
}
