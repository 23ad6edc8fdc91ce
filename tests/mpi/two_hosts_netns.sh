#!/usr/bin/env bash
# One run over two hosts: this machine and a network namespace made here,
# joined by a veth pair on a private /30 (as the CURVE test does), Open MPI
# over TCP between them (btl tcp, its daemon launched in the namespace by
# netns_agent.sh where ssh would be). chute-run on 2 + 2 ranks gives the
# one-process summary and final data file byte for byte, and a chuted run
# on 2 + 2 ranks (Scene.processes) the final state of the run in chuted's
# process; a rank killed -9 on the second host ends the job (mpirun exits
# non-zero, no hang).
# Needs root and iproute2; skipped (exit 77) where a namespace cannot be made.
# Arguments: build dir, mpiexec.
set -euo pipefail
build=$(cd "$1" && pwd)
mpiexec=$2
here=$(cd "$(dirname "$0")" && pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }
skip() { echo "SKIP: $*"; exit 77; }
[[ $(id -u) -eq 0 ]] || skip "needs root to make a network namespace"
command -v ip > /dev/null || skip "no ip (iproute2)"
command -v unshare > /dev/null || skip "no unshare (util-linux)"
ns="chute-mpi-$$"
host_if="cma$$"
ns_if="cmb$$"
net=$((10 + $$ % 240))
host_a="10.232.$net.1"
host_b="10.232.$net.2"
tmp=$(mktemp -d)
source "$here/../netns_pair.sh"
cleanup() {
  netns_pair_remove "$ns" "$host_if"
  rm -rf "$tmp"
}
trap cleanup EXIT
netns_pair_make "$ns" "$host_if" "$ns_if" "$host_a" "$host_b" "$tmp/netns.err" ||
  skip "cannot make a network namespace: $(cat "$tmp/netns.err")"
export "CHUTE_NETNS_FOR_${host_b//./_}=$ns"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive

run="$build/apps/chute-run"
mpi=("$mpiexec" --oversubscribe --host "$host_a:2,$host_b:2" -np 4
     --mca plm_rsh_agent "$here/netns_agent.sh" --mca btl tcp,self
     --mca oob_tcp_if_include "10.232.$net.0/30" --mca btl_tcp_if_include "10.232.$net.0/30"
     -x OMP_NUM_THREADS -x OMP_WAIT_POLICY)
args=(-n 1500 --time 4 --accuracy fast --theta 26 --json -q)
summary() { python3 "$here/summary_without_speed.py" "$1"; }

"$run" "${args[@]}" --write-data "$tmp/one.data" > "$tmp/one.json"
# Where each rank ran: two on each host.
"${mpi[@]}" hostname > "$tmp/hosts" 2> "$tmp/hosts.err" || fail "mpirun over two hosts: $(cat "$tmp/hosts.err")"
[[ $(grep -cx "$host_b" "$tmp/hosts") -eq 2 ]] || fail "not two ranks in the namespace: $(cat "$tmp/hosts")"
"${mpi[@]}" "$run" "${args[@]}" --write-data "$tmp/shared.data" > "$tmp/shared.json" 2> "$tmp/shared.err" ||
  fail "chute-run over two hosts: $(cat "$tmp/shared.err")"
[[ "$(summary "$tmp/one.json")" == "$(summary "$tmp/shared.json")" ]] ||
  fail "the summary over two hosts differs: $(cat "$tmp/one.json" "$tmp/shared.json")"
cmp "$tmp/one.data" "$tmp/shared.data" || fail "the data file over two hosts differs"
echo "ok: 2 + 2 ranks over two hosts: the one-process summary and data file"

# A chuted run on 4 ranks over the two hosts (Scene.processes, its mpirun
# given the hosts: mpi's arguments but the launcher and -np 4, which chuted
# adds; idle ranks yield, for four of them and chuted share two cores):
# the final state of the same run in chuted's process. Each step is a round
# trip to chuted, so the run is short.
ctl=("$build/client/chutectl" --commands "ipc://$tmp/commands" --stream "ipc://$tmp/stream")
"$build/server/chuted" --commands "ipc://$tmp/commands" --stream "ipc://$tmp/stream" --run-dir "$tmp/runs" \
  --max-runs 4 --mpirun "$mpiexec" --mpirun-args "${mpi[*]:1:3} ${mpi[*]:6} --mca mpi_yield_when_idle 1" > "$tmp/chuted.log" 2>&1 &
server=$!
for p in 1 4; do
  echo "{\"pile_count\": 1500, \"tilt_deg\": 26, \"accuracy\": \"fast\", \"seed\": 3, \"processes\": $p}" > "$tmp/p$p.json"
done
for _ in $(seq 100); do "${ctl[@]}" --timeout 1 list > /dev/null 2>&1 && break; sleep 0.1; done
alone=$("${ctl[@]}" start --scene "$tmp/p1.json" --time 0.5)
shared=$("${ctl[@]}" start --scene "$tmp/p4.json" --time 0.5)
for id in "$alone" "$shared"; do
  for _ in $(seq 3000); do [[ -f "$tmp/runs/$id/finished" ]] && break; sleep 0.1; done
  grep -q "^finished" "$tmp/runs/$id/finished" 2> /dev/null ||
    { kill "$server"; fail "chuted's $id did not finish: $(cat "$tmp/runs/$id/finished" 2> /dev/null) $(tail -5 "$tmp/chuted.log")"; }
done
kill "$server"
grep -q "$shared: shared among 4 MPI ranks" "$tmp/chuted.log" || fail "chuted's run did not go on 4 ranks"
/usr/bin/python3 "$here/same_state.py" "$tmp/runs/$alone/final.h5" "$tmp/runs/$shared/final.h5" ||
  fail "chuted's run on 4 ranks over two hosts ended in another state"
echo "ok: a chuted run on 2 + 2 ranks over two hosts: the state of the run in chuted's process"

# A rank killed on the second host: the job ends, non-zero, within a minute.
"${mpi[@]}" "$run" -n 1500 --time 200 --accuracy fast -q > /dev/null 2> "$tmp/killed.err" &
job=$!
for _ in $(seq 100); do
  victim=$(ip netns pids "$ns" | while read -r p; do
    if [[ "$(cat /proc/"$p"/comm 2> /dev/null || true)" == chute-run ]]; then echo "$p"; fi
  done | head -1 || true)
  [[ -n "$victim" ]] && break
  sleep 0.2
done
[[ -n "$victim" ]] || fail "no chute-run rank in the namespace"
sleep 2
kill -9 "$victim"
for _ in $(seq 60); do
  kill -0 "$job" 2> /dev/null || break
  sleep 1
done
if kill -0 "$job" 2> /dev/null; then
  kill -9 "$job"
  fail "mpirun still running 60 s after a rank on the second host was killed"
fi
set +e
wait "$job"
code=$?
set -e
[[ $code -ne 0 ]] || fail "mpirun exited 0 after a rank was killed"
echo "ok: a rank killed on the second host ended the job (exit $code)"
