#pragma once
// The options both halves of ours in the LAMMPS comparison take alike
// (lammps_peer.cpp on threads, mpi_peer.cpp on ranks): the contact law, the
// friction, the timed steps and the trace interval.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

struct PeerModelOptions {
  std::string law = "hertz";
  double mu = 0.5;
  std::int64_t steps = 20000;
  std::int64_t trace_every = 1000;
};

inline void add_model_options(CLI::App& app, PeerModelOptions& o) {
  app.add_option("--law", o.law, "contact law: hertz or linear")
      ->check(CLI::IsMember({"hertz", "linear"}))
      ->capture_default_str();
  app.add_option("--mu", o.mu, "friction coefficient (0: frictionless)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--steps", o.steps, "timed steps")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--trace-every", o.trace_every, "steps between mean v_x traces (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}
