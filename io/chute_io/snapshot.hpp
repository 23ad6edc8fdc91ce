#pragma once
// Snapshot series for looking at a run: one HDF5 file <stem>.h5 with a group
// per snapshot, and <stem>.xmf, an XDMF 3 description of the whole series as
// a temporal collection of point clouds, which ParaView (XDMF3 reader) and
// VisIt open as a time series.
//
// <stem>.h5 layout (version 1):
//   /                  attributes format = "chute-snapshots", version = 1
//   /snapshots/<k>     k = 0, 1, ... in order of writing; attributes step (int64), time
//       position, velocity     n x 3 doubles (positions wrapped into the box)
//       diameter               n doubles
//       fixed                  n uint8 (1 for base particles)
//       id                     n int32 (the engine's stable ids; storage order varies)
//   /polyvertex/<n>    int32 0 .. n-1, the point connectivity XDMF readers want,
//                      one per particle count that occurs (usually one)
//
// The HDF5 file is flushed after every snapshot and the .xmf replaced
// atomically, so a writer killed at any point leaves both readable, holding
// every snapshot that was complete.
#include <cstdint>
#include <memory>
#include <string>

#include "chute/particles.hpp"
#include "chute/simulation.hpp"
#include "chute_files/file_formats.hpp"
#include "chute_io/errors.hpp"

namespace chute_io {

using chute_files::kSnapshotFormat;
using chute_files::kSnapshotVersion;

class SnapshotSeries {
 public:
  // Creates <stem>.h5 (replacing any file of that name) and <stem>.xmf.
  // Throws Error naming the file if either cannot be written.
  explicit SnapshotSeries(const std::string& stem);
  SnapshotSeries(SnapshotSeries&&) noexcept;
  SnapshotSeries& operator=(SnapshotSeries&&) noexcept;
  ~SnapshotSeries();  // closes the file; errors are lost there, so call close() to see them

  // Appends a snapshot of the particles at `step` and simulated `time`.
  void write(const chute::Particles& particles, std::int64_t step, double time);
  void write(const chute::Simulation& simulation);

  // Number of snapshots written (and described in the .xmf).
  std::size_t size() const;
  const std::string& hdf5_path() const;
  const std::string& xdmf_path() const;

  // Closes the HDF5 file, throwing Error if that fails. Further writes throw.
  void close();

 private:
  struct Impl;  // holds the HDF5 handles, so this header needs no hdf5.h
  std::unique_ptr<Impl> impl_;
};

}  // namespace chute_io
