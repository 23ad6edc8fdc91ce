#!/usr/bin/env bash
# The main job on built-in defaults: the service workflow. Builds, starts
# chuted on loopback (run directory: a new temporary folder, kept), runs
# examples/protocols/quick.protocol with chutectl (it records quick.h5 in the
# output folder), then prints a summary of the recorded file and draws its
# profiles and energy trace beside it (chutectl plot: the PNGs' paths are
# the last lines of the output). Exits nonzero
# if any step fails; chuted is stopped on exit.
#
#   ./deploy/main-job.sh [--out DIR] [--protocol FILE]
#   ./deploy/main-job.sh --engine-only [chute-run options]
#
# --engine-only: the former main job, the engine alone (chute-run: the seed
# paper's standard chute, A = 20 x 10, N = 6000, slab base, 24 degrees for
# 20 tau; see `build/apps/chute-run --help`).
# Environment: BUILD_DIR (default build), CHUTE_SKIP_BUILD=1 to use the
# binaries already built there, CHUTE_PORT (commands; stream is +1; default
# 5555).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
build_dir=${BUILD_DIR:-build}
[[ "$build_dir" = /* ]] || build_dir="$root/$build_dir"

if [[ "${1:-}" == "--engine-only" ]]; then
  shift
  # The build talks on stderr, so that stdout is chute-run's alone (--json).
  [[ "${CHUTE_SKIP_BUILD:-}" == 1 ]] || ./deploy/build.sh >&2
  exec "$build_dir/apps/chute-run" "$@"
fi

out=.
protocol=examples/protocols/quick.protocol
while (( $# )); do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --protocol) protocol=$2; shift 2 ;;
    -h|--help) sed -n '2,/^set /{/^#/s/^# \{0,1\}//p}' "$0"; exit 0 ;;
    *) echo "main-job: unknown argument $1" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
out=$(cd "$out" && pwd)
protocol=$(cd "$(dirname "$protocol")" && pwd)/$(basename "$protocol")

[[ "${CHUTE_SKIP_BUILD:-}" == 1 ]] || ./deploy/build.sh >&2

# The summary: a few lines read from the recorded file with the HDF5 C API
# (h5cc comes with libhdf5-dev), built next to the other binaries.
summary="$build_dir/h5-summary"
summary_src="$build_dir/h5-summary.c"
cat > "$summary_src.new" <<'EOF'
#include <hdf5.h>
#include <stdio.h>
#include <stdlib.h>
static hssize_t count(hid_t f, const char* path) {
  if (H5Lexists(f, path, H5P_DEFAULT) <= 0) return 0;
  hid_t d = H5Dopen2(f, path, H5P_DEFAULT), s = H5Dget_space(d);
  hsize_t dims[2] = {0, 0};
  H5Sget_simple_extent_dims(s, dims, NULL);
  H5Sclose(s); H5Dclose(d);
  return (hssize_t)dims[0];
}
static int read_all(hid_t f, const char* path, hid_t type, void* buf) {
  hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
  if (d < 0) return -1;
  herr_t e = H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
  H5Dclose(d);
  return e < 0 ? -1 : 0;
}
int main(int argc, char** argv) {
  if (argc != 2) { fprintf(stderr, "usage: h5-summary FILE.h5\n"); return 2; }
  hid_t f = H5Fopen(argv[1], H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) { fprintf(stderr, "cannot open %s\n", argv[1]); return 1; }
  hssize_t frames = count(f, "/profiles/end_step"), traces = count(f, "/traces/step");
  hssize_t commands = count(f, "/commands/applied_step");
  printf("%s\n  profile frames: %lld\n  trace samples:  %lld\n", argv[1], (long long)frames, (long long)traces);
  if (traces <= 0) { fprintf(stderr, "no trace samples\n"); return 1; }
  double *vx = malloc(traces * sizeof *vx), *ke = malloc(traces * sizeof *ke), *t = malloc(traces * sizeof *t);
  long long* step = malloc(traces * sizeof *step);
  if (read_all(f, "/traces/mean_velocity_x", H5T_NATIVE_DOUBLE, vx) || read_all(f, "/traces/kinetic_energy_per_particle", H5T_NATIVE_DOUBLE, ke) ||
      read_all(f, "/traces/time", H5T_NATIVE_DOUBLE, t) || read_all(f, "/traces/step", H5T_NATIVE_LLONG, step)) {
    fprintf(stderr, "cannot read /traces\n"); return 1;
  }
  hssize_t n = traces - 1;
  printf("  final (step %lld, t = %.3f tau): mean v_x = %.6g sqrt(g d), kinetic energy = %.6g m g d per particle\n",
         step[n], t[n], vx[n], ke[n]);
  printf("  applied commands: %lld\n", (long long)commands);
  if (commands > 0) {
    long long* at = malloc(commands * sizeof *at);
    char** req = malloc(commands * sizeof *req);
    hid_t str = H5Tcopy(H5T_C_S1);
    H5Tset_size(str, H5T_VARIABLE);
    H5Tset_cset(str, H5T_CSET_UTF8);
    if (read_all(f, "/commands/applied_step", H5T_NATIVE_LLONG, at) || read_all(f, "/commands/request", str, req)) {
      fprintf(stderr, "cannot read /commands\n"); return 1;
    }
    for (hssize_t i = 0; i < commands; ++i) printf("    after step %lld: %s\n", at[i], req[i]);
  }
  const char* kinds[] = {"profile", "trace", "status", "command"};
  for (int k = 0; k < 4; ++k) {
    char path[64];
    snprintf(path, sizeof path, "/gaps/%s", kinds[k]);
    hssize_t g = count(f, path);
    if (g > 0) printf("  gaps in %s messages: %lld\n", kinds[k], (long long)g);
  }
  H5Fclose(f);
  return 0;
}
EOF
if ! cmp -s "$summary_src.new" "$summary_src" || [[ ! -x "$summary" ]]; then
  mv "$summary_src.new" "$summary_src"
  (cd "$build_dir" && h5cc -O1 -o h5-summary h5-summary.c && rm -f h5-summary.o)
else
  rm "$summary_src.new"
fi

port=${CHUTE_PORT:-5555}
commands="tcp://127.0.0.1:$port"
stream="tcp://127.0.0.1:$((port + 1))"
run_dir=$(mktemp -d "${TMPDIR:-/tmp}/chute-main-job.XXXXXX")
"$build_dir/server/chuted" --commands "$commands" --stream "$stream" --run-dir "$run_dir" 2> "$run_dir/chuted.log" &
chuted_pid=$!
stop_chuted() {
  if kill -0 "$chuted_pid" 2>/dev/null; then
    kill -TERM "$chuted_pid" 2>/dev/null || true
    wait "$chuted_pid" 2>/dev/null || true
  fi
}
trap stop_chuted EXIT
# Ready when it answers a List.
for _ in $(seq 50); do
  "$build_dir/client/chutectl" --commands "$commands" --stream "$stream" --timeout 1 --quiet list >/dev/null 2>&1 && break
  kill -0 "$chuted_pid" 2>/dev/null || { echo "main-job: chuted exited (see $run_dir/chuted.log)" >&2; exit 1; }
  sleep 0.2
done

echo "main-job: chuted on $commands / $stream, run dir $run_dir" >&2
start=$(date +%s)
(cd "$out" && "$build_dir/client/chutectl" --commands "$commands" --stream "$stream" protocol "$protocol")
echo "main-job: protocol done in $(( $(date +%s) - start )) s" >&2

recorded=$(sed -n 's/^[[:space:]]*record[[:space:]]\+\([^[:space:]#]\+\).*/\1/p' "$protocol" | head -n 1)
[[ -n "$recorded" ]] || { echo "main-job: $protocol records nothing" >&2; exit 1; }
[[ "$recorded" = /* ]] || recorded="$out/$recorded"
"$summary" "$recorded"
echo "main-job: pictures of $recorded:" >&2
"$build_dir/client/chutectl" plot "$recorded"
