#!/usr/bin/env bash
# The default suites under a sanitizer, on purpose (RELIABILITY.md records
# the runs):
#
#   tests/sanitize.sh address    # AddressSanitizer + UndefinedBehaviorSanitizer (LeakSanitizer too)
#   tests/sanitize.sh thread     # ThreadSanitizer, OpenMP through clang's runtime and its Archer tool
#
# Builds the CMake preset sanitize-address or sanitize-thread (clang 14, one
# clone of the contact kernels) in build-asan/ or build-tsan/, then runs the
# engine, server, client and service suites (ctest labels unit and service,
# less the checks that run no project binary). Every sanitizer report goes
# to a file under the build folder's sanitizer-reports/, from the tests and
# from the servers and clients they start alike; the run fails when a test
# fails or any report was written. Suppressions: tests/sanitizers/*.supp,
# each with its reason. Extra arguments go to ctest (for example -R Server).
set -euo pipefail
cd "$(dirname "$0")/.."
kind="${1:-}"
case "$kind" in
  address) preset=sanitize-address; dir=build-asan ;;
  thread) preset=sanitize-thread; dir=build-tsan ;;
  *) echo "usage: tests/sanitize.sh address|thread [ctest arguments]" >&2; exit 2 ;;
esac
shift
./deploy/install-deps.sh --with-sanitizers

[[ -f "$dir/CMakeCache.txt" ]] || cmake --preset "$preset"
cmake --build "$dir"

root="$PWD"
reports="$root/$dir/sanitizer-reports"
rm -rf "$reports"
mkdir -p "$reports"
supp="$root/tests/sanitizers"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$reports/ubsan:suppressions=$supp/ubsan.supp"
# The fast unwinder (ASan's default) for every binary but test_fuzz, which
# asks for the full one itself (tests/test_fuzz.cpp says why).
# allocator_may_return_null: the regression checkpoints make HDF5 ask for
# 1 TiB, which the system's allocator refuses (the reader then refuses the
# file); ASan's would abort instead (RELIABILITY.md).
export ASAN_OPTIONS="suppressions=$supp/asan.supp:allocator_may_return_null=1:halt_on_error=1:detect_leaks=1:strict_init_order=1:check_initialization_order=1:log_path=$reports/asan"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
# ignore_noninstrumented_modules: libomp's own lock handling, which
# ThreadSanitizer cannot see, reported as races (tests/sanitizers/tsan.supp);
# allocator_may_return_null as for ASan above.
export TSAN_OPTIONS="ignore_noninstrumented_modules=1:allocator_may_return_null=1:halt_on_error=1:second_deadlock_stack=1:log_path=$reports/tsan:suppressions=$supp/tsan.supp"
# Archer tells ThreadSanitizer about OpenMP's barriers and reductions;
# without it every parallel region would be reported as racing.
[[ "$kind" == thread ]] && export OMP_TOOL_LIBRARIES=/usr/lib/llvm-14/lib/libarcher.so ARCHER_OPTIONS="verbose=0"
# OpenMP's threads sleep at a barrier instead of spinning: on a machine with
# other work the spinning threads of an oversubscribed core slowed a team
# many times over (a Threads case did not end in 10 minutes; passive, 80-105
# s). It changes no result and no check.
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"

status=0
# Left out: the format and include checks, the Python analysis' unit tests
# and the plot check (no sanitized binary in them), the network-namespace
# test (root's netns only; it runs in the default suite).
ctest --test-dir "$dir" --output-on-failure --parallel "$(nproc)" --timeout 3000 -L "unit|service" \
  -E "Format|Boundaries|Python.Unit|Chutectl.Plot|CurveAuthAcrossANamespace" "$@" || status=$?
# A report is an error of a sanitizer, a UBSan runtime error or a TSan
# warning; a file that holds only the allocator's notes of a refused huge
# allocation (allocator_may_return_null above) is listed, not counted.
found=0
for f in "$reports"/*; do
  [[ -f "$f" ]] || continue
  if grep -qE "ERROR: [A-Za-z]+Sanitizer|runtime error:|WARNING: ThreadSanitizer:" "$f"; then
    found=$((found + 1))
    echo "== $f" >&2
    head -40 "$f" >&2
  else
    echo "sanitize.sh: a note, not a report: $f: $(head -1 "$f")" >&2
  fi
done
if (( found > 0 )); then
  echo "sanitize.sh: $found sanitizer report(s) in $reports (above)" >&2
  status=1
fi
(( status == 0 )) && echo "sanitize.sh: $kind: every test passed, no sanitizer report"
exit "$status"
