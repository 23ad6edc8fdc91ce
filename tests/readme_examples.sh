#!/usr/bin/env bash
# The READMEs' examples, run as written (from the checkout's root, with the
# tree already built: CHUTE_SKIP_BUILD=1 for main-job.sh). Each must exit 0
# and leave what the README says it leaves. Not run here, and why:
#   ./deploy/install-deps.sh, build.sh, test.sh   the set-up that runs this test
#   main-job.sh --protocol .../cessation.protocol  hours (the paper's large base)
#   campaigns/run.sh all / flowline               hours (docs/reproduction.md's campaigns)
#   sudo apt-get install, systemctl, docker       a system's packages, init and a registry
#   tests/sanitize.sh, tests/fuzz.sh              clang builds of their own and 40 minutes or more
#     (tests/package_check.sh checks the .deb and the unit instead)
# Arguments: source dir. Files the examples write in the checkout are the
# ones .gitignore names; they are removed again at the end.
set -euo pipefail
cd "$1"
export CHUTE_SKIP_BUILD=1
made=(results state.data after.data pile.h5 pile.xmf runs-a runs-b small-campaign quick.h5 quick-profiles.png
      quick-energy.png)
pids=()
logs=$(mktemp -d)
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "${made[@]}" build/package-readme "$logs"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }
for f in "${made[@]}"; do [[ ! -e "$f" ]] || fail "$f exists before the examples run; move it away first"; done
step() { echo "== $*"; }

step "README: the main job into results/"
./deploy/main-job.sh --out results > "$logs/main-job.log" 2>&1 || { cat "$logs/main-job.log"; fail "main-job.sh --out results"; }
[[ -s results/quick.h5 && -s results/quick-profiles.png ]] || fail "main-job.sh --out results left no quick.h5 and pictures"

step "README: the engine alone, a state written and read back"
./deploy/main-job.sh --engine-only --n 2000 --theta 22 --time 50 --json --write-data state.data > "$logs/engine.json"
/usr/bin/python3 -c "import json, sys; json.load(open(sys.argv[1]))" "$logs/engine.json" || fail "--json is not pure JSON"
./deploy/main-job.sh --engine-only --read-data state.data --theta 24 --time 10 --write-data after.data > /dev/null
[[ -s after.data ]] || fail "no after.data"

step "README: one run over MPI ranks"
# As root (CI), Open MPI must be told that is meant (the README says so).
OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1 \
  mpirun -np 2 build/apps/chute-run --n 2000 --time 2 --json > "$logs/mpi.json" 2> "$logs/mpi.err" ||
  { cat "$logs/mpi.err"; fail "mpirun -np 2 chute-run"; }
/usr/bin/python3 -c "import json, sys; assert json.load(open(sys.argv[1]))['ranks'] == 2" "$logs/mpi.json" ||
  fail "mpirun -np 2 chute-run: not one JSON summary of 2 ranks"

step "README: snapshots for ParaView"
./deploy/main-job.sh --engine-only --n 2000 --time 5 --snapshot-every 0.5 --snapshots pile > /dev/null
grep -c "<Grid Name=\"step" pile.xmf | grep -qx 11 || fail "pile.xmf does not hold 11 snapshots"

step "README: a campaign over two servers"
build/server/chuted --run-dir runs-a --max-runs 1 2> /dev/null &
pids+=($!)
build/server/chuted --run-dir runs-b --max-runs 1 --commands tcp://127.0.0.1:5557 --stream tcp://127.0.0.1:5558 \
  2> /dev/null &
pids+=($!)
for port in 5555 5557; do
  for _ in $(seq 50); do
    build/client/chutectl --commands "tcp://127.0.0.1:$port" --timeout 1 --quiet list > /dev/null 2>&1 && break
    sleep 0.2
  done
done
build/client/chutectl campaign run examples/campaigns/small.toml --servers 127.0.0.1:5555,127.0.0.1:5557 > /dev/null
build/client/chutectl campaign status examples/campaigns/small.toml | grep -q "6 done" \
  || fail "the small campaign is not done: $(build/client/chutectl campaign status examples/campaigns/small.toml)"

step "client/README: the Python client's example (on the first server)"
PYTHONPATH=python:build/python /usr/bin/python3 examples/python_client.py > "$logs/python.log" \
  || { cat "$logs/python.log"; fail "examples/python_client.py"; }
grep -q "traces; after 6 tau" "$logs/python.log" || fail "examples/python_client.py printed no averages"

step "README / campaigns/README: the report remakes docs/reproduction.md and its results file from the committed summaries, byte for byte"
/usr/bin/python3 campaigns/report.py > /dev/null
if git rev-parse --git-dir > /dev/null 2>&1; then
  git diff --quiet -- docs/reproduction.md docs/reproduction/results.json docs/speed-accuracy.md \
    || fail "campaigns/report.py changed docs/reproduction.md, its results.json or docs/speed-accuracy.md: $(git diff --stat -- docs)"
fi

step "deploy/README: the package"
cpack --config build/CPackConfig.cmake -B build/package-readme > /dev/null
ls build/package-readme/chute-flow_*_amd64.deb > /dev/null || fail "no .deb"

echo "README examples: all that can run here ran as written"
