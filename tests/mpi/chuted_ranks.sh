#!/usr/bin/env bash
# chuted hosting runs on MPI processes (Scene.processes): a run on 2 ranks
# streams the same profile frames and trace samples, and ends in the same
# final state, bit for bit, as the run in chuted's own process; so does one
# on 3 ranks whose rank is killed -9 (chuted starts a new job from the last
# checkpoint and the event log), and one whose chuted is killed -9 (its job
# ends with it; the restarted chuted resumes it), each with a ramp it
# acknowledged before the kill. A run of more processes
# than max-runs slots, and of 0 processes, is refused naming the field; a
# job that never starts is tried three times, then the run fails.
# Usage: chuted_ranks.sh BUILD_DIR MPIEXEC
set -euo pipefail
build=$1
mpiexec=$2
here=$(dirname "$0")
work=$(mktemp -d)
server_pid=
cleanup() {
  [[ -n "$server_pid" ]] && kill "$server_pid" 2> /dev/null && wait "$server_pid" 2> /dev/null
  pkill -9 -f "chute-ranks .*$work" 2> /dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive
ctl=("$build/client/chutectl" --commands "ipc://$work/commands" --stream "ipc://$work/stream")
start_server() {
  "$build/server/chuted" --commands "ipc://$work/commands" --stream "ipc://$work/stream" --run-dir "$work/runs" \
    --max-runs 4 --mpirun "$mpiexec" --mpirun-args "--oversubscribe" >> "$work/chuted.log" 2>&1 &
  server_pid=$!
  for _ in $(seq 100); do "${ctl[@]}" --timeout 1 list > /dev/null 2>&1 && return; sleep 0.1; done
  echo "FAIL: chuted did not answer"; cat "$work/chuted.log"; exit 1
}
phase() { "${ctl[@]}" list | awk -v id="$1" '$1 == id { print $2 }'; }
wait_ended() {
  for _ in $(seq 1200); do
    case "$(phase "$1")" in FINISHED) return ;; FAILED | STOPPED) break ;; esac
    sleep 0.1
  done
  echo "FAIL: $1 did not finish ($(phase "$1"))"; "${ctl[@]}" status "$1" || true; tail -20 "$work/chuted.log"; exit 1
}
scene() {  # scene FILE PROCESSES
  cat > "$1" << JSON
{"pile_count": 1500, "tilt_deg": 26, "accuracy": "fast", "seed": 3, "processes": $2,
 "profile": {"bin_width": 0.5, "window": 200, "every": 20}, "trace_interval": 20, "checkpoint_interval": 400}
JSON
}
for p in 1 2 3 5 0; do scene "$work/p$p.json" "$p"; done
start_server

# The stream and the final state: 1 process against 2 ranks.
one=$("${ctl[@]}" start --scene "$work/p1.json" --time 3 --hold)
two=$("${ctl[@]}" start --scene "$work/p2.json" --time 3 --hold)
"${ctl[@]}" --quiet record "$one" -o "$work/one.h5" &
rec1=$!
"${ctl[@]}" --quiet record "$two" -o "$work/two.h5" &
rec2=$!
sleep 1  # both recorders subscribed before the runs move
"${ctl[@]}" hold "$one" > /dev/null
"${ctl[@]}" hold "$two" > /dev/null
wait "$rec1" "$rec2"
wait_ended "$one"
wait_ended "$two"
grep -q "$two: shared among 2 MPI ranks" "$work/chuted.log" || { echo "FAIL: $two did not run on 2 ranks"; exit 1; }
/usr/bin/python3 "$here/same_stream.py" "$work/one.h5" "$work/two.h5"
/usr/bin/python3 "$here/same_state.py" "$work/runs/$one/final.h5" "$work/runs/$two/final.h5"
echo "ok: a run on 2 ranks streams and ends as the run in chuted's process"

# A rank killed -9: a new job from the last checkpoint, the same end. Each
# long run is sent a ramp for 5 tau, acknowledged before anything is
# killed: the runs that lose their job must still apply it.
ramp() { "${ctl[@]}" tilt "$1" 23 --rate 2 --at-time 5 > /dev/null; }
long_one=$("${ctl[@]}" start --scene "$work/p1.json" --time 8)
ramp "$long_one"
killed=$("${ctl[@]}" start --scene "$work/p3.json" --time 8)
ramp "$killed"
for _ in $(seq 600); do [[ -f "$work/runs/$killed/checkpoint.h5" ]] && break; sleep 0.05; done
[[ -f "$work/runs/$killed/checkpoint.h5" ]] || { echo "FAIL: $killed wrote no checkpoint"; exit 1; }
victim=$(pgrep -f "chute-ranks .*$work/runs/$killed/" | tail -1 || true)
[[ -n "$victim" ]] || { echo "FAIL: no rank of $killed to kill"; exit 1; }
kill -9 "$victim"
wait_ended "$long_one"
wait_ended "$killed"
grep -q "$killed: a new MPI job from the checkpoint at step" "$work/chuted.log" ||
  { echo "FAIL: $killed did not start a new job"; tail -20 "$work/chuted.log"; exit 1; }
/usr/bin/python3 "$here/same_state.py" "$work/runs/$long_one/final.h5" "$work/runs/$killed/final.h5"
echo "ok: a run on 3 ranks with a rank killed -9 went on from its checkpoint to the same end"

# chuted killed -9: the job ends with it; the restarted chuted resumes the run.
orphaned=$("${ctl[@]}" start --scene "$work/p2.json" --time 8)
ramp "$orphaned"
for _ in $(seq 600); do [[ -f "$work/runs/$orphaned/checkpoint.h5" ]] && break; sleep 0.05; done
[[ -f "$work/runs/$orphaned/checkpoint.h5" ]] || { echo "FAIL: $orphaned wrote no checkpoint"; exit 1; }
kill -9 "$server_pid"
wait "$server_pid" 2> /dev/null || true
server_pid=
for _ in $(seq 100); do pgrep -f "chute-ranks .*$work/runs/$orphaned/" > /dev/null || break; sleep 0.1; done
if pgrep -f "chute-ranks .*$work/runs/$orphaned/" > /dev/null; then
  echo "FAIL: the ranks of $orphaned outlived chuted by 10 s"; exit 1
fi
start_server
wait_ended "$orphaned"
/usr/bin/python3 "$here/same_state.py" "$work/runs/$long_one/final.h5" "$work/runs/$orphaned/final.h5"
echo "ok: chuted killed -9: its run's ranks ended with it; the restarted chuted resumed it to the same end"

# A job that never starts (a launcher that exits at once) is tried three times
# from the same state, then the run fails saying so.
kill "$server_pid"
wait "$server_pid" 2> /dev/null || true
"$build/server/chuted" --commands "ipc://$work/commands" --stream "ipc://$work/stream" --run-dir "$work/runs" \
  --max-runs 4 --mpirun /bin/false >> "$work/chuted.log" 2>&1 &
server_pid=$!
for _ in $(seq 100); do "${ctl[@]}" --timeout 1 list > /dev/null 2>&1 && break; sleep 0.1; done
never=$("${ctl[@]}" start --scene "$work/p2.json" --time 1)
for _ in $(seq 600); do [[ "$(phase "$never")" == FAILED ]] && break; sleep 0.1; done
[[ "$(phase "$never")" == FAILED ]] || { echo "FAIL: $never did not fail ($(phase "$never"))"; exit 1; }
grep -q "$never: failed: its MPI job was lost 3 times in a row" "$work/chuted.log" ||
  { echo "FAIL: $never failed otherwise"; grep "$never" "$work/chuted.log" | tail -5; exit 1; }
echo "ok: a job that never starts is tried three times, then the run fails saying so"

# Refused, naming the field.
for p in 5 0; do
  if "${ctl[@]}" start --scene "$work/p$p.json" --time 1 > "$work/out" 2> "$work/err"; then
    echo "FAIL: a run on $p processes was accepted"; exit 1
  fi
  grep -q "processes" "$work/err" || { echo "FAIL: the refusal of $p processes names no field"; cat "$work/err"; exit 1; }
  echo "ok: $p processes refused: $(head -1 "$work/err")"
done
