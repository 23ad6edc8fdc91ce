#!/usr/bin/env bash
# Installs every build, test and benchmark dependency from Debian's archive.
# Idempotent: packages already present are left as they are.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev
  libzmq3-dev cppzmq-dev
  libprotobuf-dev protobuf-compiler zlib1g-dev
  libhdf5-dev
  libgtest-dev libgmock-dev
  libcli11-dev libfmt-dev libspdlog-dev
  libtomlplusplus-dev
  # one run shared among processes and hosts (engine/chute_mpi): Open MPI
  libopenmpi-dev openmpi-bin
  # a one-node Slurm cluster, made by the test of runs under an allocation
  # (tests/mpi/slurm_single_node.sh)
  slurmd slurmctld slurm-client munge
  # analysis, figures and tests of the Python side (Debian's own builds)
  python3 python3-numpy python3-scipy python3-matplotlib python3-h5py
  # the Python client (chute.client): ZeroMQ and the compiled schema; an
  # independent XDMF reader for the snapshot test
  python3-zmq python3-protobuf python3-meshio
  # the dashboard (chute-web): its HTTP and WebSocket server; headless
  # Chromium for its browser tests
  python3-aiohttp chromium chromium-driver
  # the Python package as a wheel and its test (deploy/build-wheel.sh)
  python3-build python3-setuptools python3-wheel python3-venv
  # the package and its test: dpkg-shlibdeps and file (cpack's dependency
  # list), systemd-analyze
  dpkg-dev file systemd
  # the format check of the C++ sources (.clang-format)
  clang-format
)

# Installed only on request: the LAMMPS comparison's peer code; clang with
# its sanitizer runtimes, OpenMP runtime (with the Archer tool) and coverage
# tools for tests/sanitize.sh and tests/fuzz.sh.
for option in "$@"; do
  case "$option" in
    --with-lammps) packages+=(lammps) ;;
    --with-sanitizers) packages+=(clang-14 libclang-rt-14-dev libomp-14-dev llvm-14) ;;
    *) echo "install-deps.sh: unknown option '$option' (expected --with-lammps or --with-sanitizers)" >&2; exit 2 ;;
  esac
done

# The dashboard's page is bundled with npm packages (python/chute/web/page):
# node and npm from Debian where the machine has none of its own.
command -v node >/dev/null || packages+=(nodejs)
command -v npm >/dev/null || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if (( ${#missing[@]} )); then
  sudo=""
  [[ $(id -u) -ne 0 ]] && sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -q
  $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
