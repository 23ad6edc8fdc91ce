#!/usr/bin/env bash
# Under a Slurm allocation: a one-node Slurm cluster made here (munged,
# slurmctld and slurmd from Debian's packages, in a temporary folder, on
# ports of their own), then
#   srun --mpi=pmix -n 2 chute-run ...    (the PMI variables read)
#   salloc -n 2 mpirun chute-run ...      (mpirun takes its hosts from the allocation)
# each give the one-process summary and final data file byte for byte, and
#   salloc -n 2 chuted ...                (a run of processes = 2 inside it)
# gives the final state of the same run in chuted's process. Needs root and
# Slurm (deploy/install-deps.sh installs it); skipped (exit 77) where the
# daemons cannot be started. Arguments: build dir, mpiexec.
set -euo pipefail
build=$(cd "$1" && pwd)
mpiexec=$2
here=$(cd "$(dirname "$0")" && pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }
skip() { echo "SKIP: $*"; exit 77; }
[[ $(id -u) -eq 0 ]] || skip "needs root to run slurmd"
for tool in munged slurmctld slurmd srun salloc sinfo; do
  command -v "$tool" > /dev/null || skip "no $tool (apt-get install slurmd slurmctld slurm-client munge)"
done
work=$(mktemp -d)
pids=()
cleanup() {
  for f in "$work"/run/*.pid; do [[ -f "$f" ]] && kill "$(cat "$f")" 2> /dev/null; done
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  sleep 0.5
  rm -rf "$work"
}
trap cleanup EXIT
mkdir -p "$work"/{run,state,spool,munge}
node=$(hostname -s)
port=$((20000 + $$ % 20000))
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 2> /dev/null
chmod 400 "$work/munge/munge.key"
munged --force --key-file="$work/munge/munge.key" --socket="$work/run/munge.socket" \
  --pid-file="$work/run/munged.pid" --log-file="$work/munge.log" --seed-file="$work/munge/seed" ||
  skip "munged does not start: $(tail -3 "$work/munge.log" 2> /dev/null)"
cat > "$work/slurm.conf" << CONF
ClusterName=chute$$
SlurmctldHost=$node
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/run/munge.socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldPort=$port
SlurmdPort=$((port + 1))
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
ReturnToService=2
MpiDefault=none
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
NodeName=$node CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld || skip "slurmctld does not start: $(tail -3 "$work/slurmctld.log" 2> /dev/null)"
slurmd || skip "slurmd does not start: $(tail -3 "$work/slurmd.log" 2> /dev/null)"
for _ in $(seq 100); do sinfo -h -o %T 2> /dev/null | grep -qx idle && break; sleep 0.2; done
sinfo -h -o %T | grep -qx idle || skip "the node is not idle: $(sinfo 2>&1; tail -3 "$work/slurmd.log")"
echo "ok: a one-node Slurm cluster ($node)"

export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive
run="$build/apps/chute-run"
args=(-n 1500 --time 2 --accuracy fast --theta 26 --json -q)
summary() { python3 "$here/summary_without_speed.py" "$1"; }
"$run" "${args[@]}" --write-data "$work/one.data" > "$work/one.json"
timeout 300 srun -O --mpi=pmix -n 2 "$run" "${args[@]}" --write-data "$work/srun.data" > "$work/srun.json" 2> "$work/srun.err" ||
  fail "srun: $(tail -5 "$work/srun.err")"
timeout 300 salloc -O -n 2 "$mpiexec" "$run" "${args[@]}" --write-data "$work/salloc.data" > "$work/salloc.json" 2> "$work/salloc.err" ||
  fail "salloc mpirun: $(tail -5 "$work/salloc.err")"
for how in srun salloc; do
  [[ "$(summary "$work/one.json")" == "$(summary "$work/$how.json")" ]] || fail "$how: the summary differs"
  cmp "$work/one.data" "$work/$how.data" || fail "$how: the data file differs"
  python3 -c 'import json, sys; assert json.load(open(sys.argv[1]))["ranks"] == 2' "$work/$how.json" ||
    fail "$how: not 2 ranks"
done
echo "ok: srun -n 2 and salloc -n 2 mpirun: the one-process summary and data file"

# chuted inside an allocation of 2 tasks: its run on 2 ranks takes them.
cat > "$work/in_allocation.sh" << SCRIPT
set -euo pipefail
ctl=("$build/client/chutectl" --commands "ipc://$work/commands" --stream "ipc://$work/stream")
"$build/server/chuted" --commands "ipc://$work/commands" --stream "ipc://$work/stream" --run-dir "$work/runs" \
  --max-runs 2 --mpirun "$mpiexec" > "$work/chuted.log" 2>&1 &
server=\$!
for _ in \$(seq 100); do "\${ctl[@]}" --timeout 1 list > /dev/null 2>&1 && break; sleep 0.1; done
for p in 1 2; do
  echo "{\"pile_count\": 1500, \"tilt_deg\": 26, \"accuracy\": \"fast\", \"seed\": 3, \"processes\": \$p}" > "$work/p\$p.json"
  id=\$("\${ctl[@]}" start --scene "$work/p\$p.json" --time 1)
  for _ in \$(seq 1200); do [[ -f "$work/runs/\$id/finished" ]] && break; sleep 0.1; done
done
kill \$server
SCRIPT
timeout 300 salloc -O -n 2 bash "$work/in_allocation.sh" 2> "$work/in_allocation.err" ||
  fail "chuted in an allocation: $(tail -5 "$work/in_allocation.err"; tail -5 "$work/chuted.log")"
for id in run-1 run-2; do
  grep -q "^finished" "$work/runs/$id/finished" 2> /dev/null || fail "$id did not finish: $(tail -5 "$work/chuted.log")"
done
grep -q "run-2: shared among 2 MPI ranks" "$work/chuted.log" || fail "run-2 did not go on 2 ranks"
/usr/bin/python3 "$here/same_state.py" "$work/runs/run-1/final.h5" "$work/runs/run-2/final.h5" ||
  fail "chuted's run on 2 ranks in the allocation ended in another state"
echo "ok: chuted in an allocation: its run on 2 ranks ends in the state of the run in chuted's process"
