#!/usr/bin/env bash
# chute-run started by mpirun: on 2 and 3 ranks (and a 1x2 grid) the same
# summary and the same final data file, byte for byte, as on one process;
# a job with a rank killed -9 resumes from its last checkpoint on another
# rank count and ends with the uninterrupted run's data file; bad input
# exits 2 with one message, from rank 0; --domains without mpirun and scene
# options beside --resume are refused. Usage: chute_run_shared.sh BUILD_DIR MPIEXEC
set -euo pipefail
build=$1
mpiexec=$2
run="$build/apps/chute-run"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive
args=(-n 1500 --time 4 --accuracy fast --theta 26 --json -q)
summary() { python3 "$(dirname "$0")/summary_without_speed.py" "$1"; }

"$run" "${args[@]}" --write-data "$work/one.data" > "$work/one.json"
for case in "2" "3" "2 --domains 1x2"; do
  set -- $case
  ranks=$1; shift
  "$mpiexec" --oversubscribe -np "$ranks" "$run" "${args[@]}" "$@" --write-data "$work/shared.data" > "$work/shared.json"
  if [[ "$(summary "$work/one.json")" != "$(summary "$work/shared.json")" ]]; then
    echo "FAIL: $ranks ranks ($*): the summary differs"; cat "$work/one.json" "$work/shared.json"; exit 1
  fi
  cmp "$work/one.data" "$work/shared.data" || { echo "FAIL: $ranks ranks ($*): the data file differs"; exit 1; }
  python3 -c 'import json, sys; assert json.load(open(sys.argv[1]))["ranks"] == int(sys.argv[2])' "$work/shared.json" "$ranks"
  echo "ok: $ranks ranks $*: the one-process summary and data file"
done

# A rank killed -9: the job ends; the same command with --resume, on 3
# ranks, goes on from the last checkpoint to the uninterrupted run's end.
long=(-n 1500 --time 60 --accuracy fast --theta 26 -q)
"$run" "${long[@]}" --write-data "$work/long.data" > /dev/null
"$mpiexec" --oversubscribe -np 2 "$run" "${long[@]}" --checkpoint "$work/ck.h5" --checkpoint-every 5 \
  --write-data "$work/killed.data" > /dev/null 2>&1 &
job=$!
for _ in $(seq 300); do [[ -f "$work/ck.h5" ]] && break; sleep 0.05; done
[[ -f "$work/ck.h5" ]] || { echo "FAIL: no checkpoint written"; exit 1; }
victim=$(pgrep -P "$job" -x chute-run | tail -1 || true)
[[ -n "$victim" ]] || { echo "FAIL: no rank of the job to kill (it ended too soon)"; exit 1; }
kill -9 "$victim"
set +e
wait "$job"
code=$?
set -e
[[ $code -ne 0 && ! -f "$work/killed.data" ]] || { echo "FAIL: the killed job exited $code and wrote its data"; exit 1; }
"$mpiexec" --oversubscribe -np 3 "$run" --resume "$work/ck.h5" --time 60 -q --write-data "$work/resumed.data" > /dev/null
cmp "$work/long.data" "$work/resumed.data" || { echo "FAIL: the resumed run's data file differs"; exit 1; }
echo "ok: a job with a rank killed resumed from its checkpoint on 3 ranks: the uninterrupted run's data file"

# Bad input: exit 2, the message once (rank 0), nothing on stdout.
set +e
"$mpiexec" --oversubscribe -np 2 "$run" -n 500 --time 0.1 --theta 95 -q > "$work/out" 2> "$work/err"
code=$?
set -e
[[ $code -eq 2 ]] || { echo "FAIL: a bad tilt under mpirun exited $code, not 2"; cat "$work/err"; exit 1; }
[[ $(grep -c "chute-run: invalid input: tilt_deg" "$work/err") -eq 1 ]] || { echo "FAIL: not one message"; cat "$work/err"; exit 1; }
[[ ! -s "$work/out" ]] || { echo "FAIL: a refused run printed on stdout"; exit 1; }
set +e
"$mpiexec" --oversubscribe -np 2 "$run" -n 500 --time 0.1 --domains 3x1 -q 2> "$work/err"
code=$?
"$run" -n 500 --time 0.1 --domains 2x1 -q 2> "$work/err1"
code1=$?
set -e
[[ $code -eq 2 ]] && grep -q "ranks: 2 ranks cannot hold a grid of 3x1" "$work/err" ||
  { echo "FAIL: a grid for 3 ranks on 2 exited $code"; cat "$work/err"; exit 1; }
[[ $code1 -eq 2 ]] && grep -q "domains: shares a run among MPI ranks" "$work/err1" ||
  { echo "FAIL: --domains without mpirun exited $code1"; cat "$work/err1"; exit 1; }
set +e
"$run" --resume "$work/ck.h5" --theta 20 -q 2> "$work/err2"
code2=$?
set -e
[[ $code2 -eq 2 ]] && grep -q -- "--theta excludes --resume" "$work/err2" ||
  { echo "FAIL: --theta beside --resume exited $code2"; cat "$work/err2"; exit 1; }
echo "ok: bad input refused (exit 2, one message)"
