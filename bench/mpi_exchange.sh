#!/usr/bin/env bash
# What the ranks of a shared run exchange per step, against N and the rank
# count (BENCHMARKS.md, "One run over MPI ranks"): the seed's chute
# flowing at 24 deg at the paper's setting (chute-lammps-peer's state after
# its 2 tau warm-up), N = 2000 and 6000 on 20 x 10 d and N = 24000 on
# 40 x 20 d, on 2 and 4 ranks (oversubscribed on two cores: the bytes do
# not depend on the timing), 2000 steps each. Prints one line per case
# (chute-mpi-peer's, prefixed by N). Builds nothing: expects a built tree
# in $BUILD_DIR (default build).
#   BUILD_DIR=build bench/mpi_exchange.sh [--workdir DIR] > bench/mpi-scaling/exchange.txt
set -euo pipefail
BUILD_DIR=${BUILD_DIR:-build}
workdir=${BUILD_DIR}/mpi_exchange
if [[ ${1:-} == --workdir ]]; then workdir=${2:?--workdir needs a value}; fi
mkdir -p "$workdir"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive
for spec in "2000 20 10" "6000 20 10" "24000 40 20"; do
  read -r n lx ly <<<"$spec"
  data="$workdir/n$n.data"
  [[ -f $data ]] || "$BUILD_DIR/bench/chute-lammps-peer" --n "$n" --lx "$lx" --ly "$ly" --data "$data" \
    --steps 1 --trace-every 0 > /dev/null 2> "$workdir/peer.err" || { cat "$workdir/peer.err" >&2; exit 1; }
  for ranks in 2 4; do
    line=$(mpirun --allow-run-as-root --oversubscribe -np "$ranks" "$BUILD_DIR/bench/chute-mpi-peer" \
      --data "$data" --steps 2000 --trace-every 0)
    echo "N=$n Lx=$lx Ly=$ly $line"
  done
done
