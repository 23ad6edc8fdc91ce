#!/usr/bin/env bash
# Coverage-guided fuzzing (libFuzzer) of every reader of outside input, on
# purpose (RELIABILITY.md records the runs):
#
#   tests/fuzz.sh [SECONDS] [HARNESS...]    # default: 120 s for each of the seven
#
# Builds the harnesses of tests/fuzz in build-fuzz/ (the CMake preset fuzz:
# clang 14, AddressSanitizer and UBSan; FUZZ_BUILD_DIR names another folder
# configured so), seeds each corpus
# with the project's examples and fuzz_seeds' binary files, fuzzes each
# harness for SECONDS, then replays its corpus with source coverage and
# prints the share of the reader's lines and branches that the corpus
# reached (llvm-cov) as a table row. A crash, a hang (10 s on one input) or
# a sanitizer report stops that harness with its input kept under
# BUILD/fuzz/findings/HARNESS/ and fails the run; a finding, once fixed,
# goes to tests/fuzz/regressions/HARNESS/, which test_fuzz replays in the
# default suite.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-120}"
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "usage: tests/fuzz.sh [SECONDS] [HARNESS...]" >&2; exit 2; }
shift || true
all=(fuzz_request_frame fuzz_scene_json fuzz_protocol fuzz_campaign_file fuzz_event_log fuzz_checkpoint
     fuzz_lammps_data)
harnesses=("${@:-${all[@]}}")
for h in "${harnesses[@]}"; do
  [[ " ${all[*]} " == *" $h "* ]] || { echo "fuzz.sh: no harness '$h' (expected one of: ${all[*]})" >&2; exit 2; }
done

# The reader's sources whose coverage each harness reports.
declare -A sources=(
  [fuzz_request_frame]="server/chuted/request_check.cpp"
  [fuzz_scene_json]="scenefile/chute_scenejson/scene_json.cpp scenefile/chute_scenefile/scene_file.cpp scenefile/chute_scenefile/run_config.cpp"
  [fuzz_protocol]="client/chute_client/protocol.cpp"
  [fuzz_campaign_file]="client/chute_client/campaign_file.cpp"
  [fuzz_event_log]="eventlog/chute_eventlog/event_log.cpp"
  [fuzz_checkpoint]="io/chute_io/checkpoint.cpp io/chute_files/hdf5_data.cpp"
  [fuzz_lammps_data]="io/chute_io/lammps_data.cpp"
)
# HDF5 sizes some allocations from fields of the file it reads: a corrupted
# object header asks for gigabytes (seen: 4 GB; a 1 TiB request the system's
# allocator refuses, and the reader then refuses the file). That is the
# library's behaviour (RELIABILITY.md), so the checkpoint reader's limit is
# a third of this machine rather than libFuzzer's 2 GB.
declare -A limits=([fuzz_checkpoint]="-malloc_limit_mb=8192 -rss_limit_mb=8192")
declare -A examples=(
  [fuzz_scene_json]="examples/scenes"
  [fuzz_protocol]="examples/protocols"
  [fuzz_campaign_file]="examples/campaigns"
)

./deploy/install-deps.sh --with-sanitizers
build="${FUZZ_BUILD_DIR:-build-fuzz}"
[[ -f "$build/CMakeCache.txt" ]] || cmake --preset fuzz
cmake --build "$build" --target "${harnesses[@]}" fuzz_seeds

work="$PWD/$build/fuzz"
mkdir -p "$work/corpus" "$work/findings" "$work/profiles"
LLVM_PROFILE_FILE=/dev/null "$build/tests/fuzz/fuzz_seeds" "$work/seeds" >/dev/null
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# A corrupted file may make HDF5 ask for an absurd allocation (1 TiB for an
# object header whose size it read from the file): the system's allocator
# returns NULL, HDF5 fails and the reader refuses the file naming it. ASan's
# allocator would abort instead; told to return NULL, it behaves as the
# system's.
# The full stack of each allocation (fast_unwind_on_malloc=0): the leak
# suppressions name frames inside HDF5, which keeps no frame pointers.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:allocator_may_return_null=1:fast_unwind_on_malloc=0"
# Leaks of the libraries' own, each with its reason there.
export LSAN_OPTIONS="suppressions=$PWD/tests/sanitizers/lsan.supp:print_suppressions=0"

status=0
rows=()
for h in "${harnesses[@]}"; do
  corpus="$work/corpus/$h"
  mkdir -p "$corpus" "$work/findings/$h"
  [[ -d "$work/seeds/$h" ]] && cp -n "$work/seeds/$h"/* "$corpus/"
  [[ -n "${examples[$h]:-}" ]] && cp -n "${examples[$h]}"/* "$corpus/"
  [[ -d "tests/fuzz/regressions/$h" ]] && cp -n "tests/fuzz/regressions/$h"/* "$corpus/"
  echo "fuzz.sh: $h for $seconds s" >&2
  found=ok
  LLVM_PROFILE_FILE=/dev/null "$build/tests/fuzz/$h" -max_total_time="$seconds" -timeout=10 \
    ${limits[$h]:--rss_limit_mb=2048} -print_final_stats=1 -artifact_prefix="$work/findings/$h/" "$corpus" \
    > "$work/$h.log" 2>&1 || { found=FINDING; status=1; }
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/$h.log" | grep -o '[0-9]*$' || echo "?")
  # Coverage of the reader's sources by the corpus the run left.
  rm -f "$work/profiles/$h".*
  LLVM_PROFILE_FILE="$work/profiles/$h.profraw" "$build/tests/fuzz/$h" -runs=0 \
    -artifact_prefix="$work/findings/$h/replay-" "$corpus" \
    > /dev/null 2>&1 || true
  llvm-profdata-14 merge -sparse "$work/profiles/$h.profraw" -o "$work/profiles/$h.profdata"
  # shellcheck disable=SC2086
  total=$(llvm-cov-14 report "$build/tests/fuzz/$h" -instr-profile="$work/profiles/$h.profdata" \
          ${sources[$h]} | awk '/^TOTAL/ {print $10 " of lines, " $13 " of branches"}')
  files=$(find "$corpus" -type f | wc -l)
  rows+=("| $h | ${sources[$h]} | $seconds | $runs | $files | $total | $found |")
  [[ "$found" == ok ]] || { echo "fuzz.sh: $h: see $work/$h.log and $work/findings/$h/" >&2; tail -30 "$work/$h.log" >&2; }
done

echo "| harness | reader | seconds | inputs run | corpus | coverage of the reader (llvm-cov) | result |"
echo "|---|---|---:|---:|---:|---|---|"
printf '%s\n' "${rows[@]}"
exit "$status"
