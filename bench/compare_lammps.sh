#!/usr/bin/env bash
# Our engine against LAMMPS (GRANULAR, gran/hertz/history, or with --law
# linear gran/hooke/history) on the identical chute state and model: speed in particle-steps per second, and as a physics
# sanity check the mean v_x of the mobile particles along the run.
#
# Builds nothing: expects a built tree in $BUILD_DIR (default: build) with
# bench/chute-lammps-peer, and `lmp` (and for --np 2, `mpirun`) on the PATH.
#
#   BUILD_DIR=build bench/compare_lammps.sh [--np 1|2] [--repeat R] [--lammps-skin S] [--workdir DIR]
#                                           [--law hertz|linear] [--mu MU] [--data FILE] [--ours-ranks K]
#                                           [peer options]
#
# --ours-ranks K times ours as K MPI ranks of one thread each
# (bench/chute-mpi-peer under mpirun) instead of one process of --np
# threads; LAMMPS still runs on --np ranks. The state is made by
# chute-lammps-peer as before (its own timing then not used).
#
# --data FILE times both codes from this LAMMPS data file (atom type 1
# mobile, 2 base; for example a state of bench/chute-step-account) instead
# of building the seed's state.
#
# --repeat R times both codes R times, alternately, from the same state
# (default 1), and prints every round and the ratio of the best rates: on a
# shared machine the best of several rounds is the figure least disturbed by
# other load.
#
# Peer options (passed on to chute-lammps-peer): --n --lx --ly --theta --seed
# --base --warmup-time --steps. Both rates count mobile particles only (the
# base is not integrated by either code).
set -euo pipefail

BUILD_DIR=${BUILD_DIR:-build}
np=1
repeat=1
workdir=""
data_file=""
theta=24
steps=20000
thermo_every=1000
# LAMMPS' own best skin on this scene (0.05 and 0.1 measured the same
# within noise, see BENCHMARKS.md); ours is EngineParameters::skin.
lammps_skin=0.1
ours_ranks=0
law=hertz
mu=0.5
peer_args=()

die() { echo "compare_lammps.sh: $*" >&2; exit 1; }

parse_args() {
  while (($#)); do
    case "$1" in
      --np) np=${2:?--np needs a value}; shift 2 ;;
      --repeat) repeat=${2:?--repeat needs a value}; shift 2 ;;
      --lammps-skin) lammps_skin=${2:?--lammps-skin needs a value}; shift 2 ;;
      --workdir) workdir=${2:?--workdir needs a value}; shift 2 ;;
      --data) data_file=${2:?--data needs a value}; shift 2 ;;
      --ours-ranks) ours_ranks=${2:?--ours-ranks needs a value}; shift 2 ;;
      --theta) theta=${2:?}; peer_args+=("$1" "$2"); shift 2 ;;
      --law) law=${2:?--law needs a value}; peer_args+=("$1" "$2"); shift 2 ;;
      --mu) mu=${2:?--mu needs a value}; peer_args+=("$1" "$2"); shift 2 ;;
      --steps) steps=${2:?}; peer_args+=("$1" "$2"); shift 2 ;;
      --n|--lx|--ly|--seed|--base|--warmup-time) peer_args+=("$1" "${2:?$1 needs a value}"); shift 2 ;;
      -h|--help) awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "$0"; exit 0 ;;
      *) die "unknown option '$1' (see --help)" ;;
    esac
  done
  [[ $np == 1 || $np == 2 ]] || die "--np must be 1 or 2, got '$np'"
  [[ $law == hertz || $law == linear ]] || die "--law must be hertz or linear, got '$law'"
  [[ $mu =~ ^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?$ ]] || die "--mu must be a number >= 0, got '$mu'"
  [[ $steps =~ ^[0-9]+$ ]] || die "--steps must be a positive integer, got '$steps'"
  [[ $repeat =~ ^[1-9][0-9]*$ ]] || die "--repeat must be a positive integer, got '$repeat'"
  [[ $ours_ranks =~ ^[0-9]+$ ]] || die "--ours-ranks must be a whole number, got '$ours_ranks'"
}

# The model of engine/chute/contact_law.hpp in LAMMPS' terms (DESIGN.md,
# "Physics conventions"). Arguments: data file, tilt, steps.
write_lammps_input() {
  cat <<EOF
# Written by bench/compare_lammps.sh.
units           lj
atom_style      sphere
dimension       3
boundary        p p m
# Split the domain in x and y only: the box is tall and mostly empty above
# the pile, so a cut in z would leave one process idle.
processors      * * 1
comm_modify     vel yes
read_data       $1

group           mobile type 1
group           base type 2

$(pair_style_line)
pair_coeff      * *

neighbor        $lammps_skin bin
neigh_modify    delay 0 every 1 check yes exclude type 2 2

# fix freeze is what makes LAMMPS use m_eff = m_i against a base particle
# (the pair style looks for a freeze group); otherwise it would take
# m_i m_j/(m_i + m_j). It also zeroes the base's forces; the base has zero
# velocity from the data file and no integrator.
fix             hold base freeze
fix             integrate mobile nve/sphere
# chute theta: g = (sin theta, 0, -cos theta), as ours.
fix             gravity mobile gravity 1.0 chute $2

compute         mean_vx mobile reduce ave vx
thermo_style    custom step atoms ke c_mean_vx
thermo_modify   norm no format float %.15g
thermo          $thermo_every
timestep        1e-4
run             $3
EOF
}

# The contact law in LAMMPS' terms. k_t and gamma_t NULL are 2/7 k_n and
# gamma_n/2, as ours; dampflag 1: tangential damping on.
pair_style_line() {
  if [[ $law == linear ]]; then
    echo "# gran/hooke/history is our linear law with the same k_n and gamma_n."
    echo "pair_style      gran/hooke/history 2e5 NULL 50 NULL $mu 1"
  else
    echo "# LAMMPS' Hertz factor sqrt(delta R_i R_j/(R_i+R_j)) is sqrt(delta)/2 at"
    echo "# d = 1, so k_n and gamma_n are twice ours."
    echo "pair_style      gran/hertz/history 4e5 NULL 100 NULL $mu 1"
  fi
}

# Value of key=value in a line of key=value fields.
field() { sed -n "s/.*\<$1=\([^ ]*\).*/\1/p" <<<"$2"; }

# Mean v_x column of LAMMPS' thermo rows (step, mean_vx), from the log.
lammps_trace() {
  awk '/^ *Step /{on=1; next} /^Loop time/{on=0} on && $1 ~ /^[0-9]+$/ {print $1, $4}' "$1"
}

# Our engine; the first round builds the state and writes the data file,
# later ones time from that file. Argument: round.
run_ours() {
  local reuse=()
  (($1 == 1)) && [[ -z $data_file ]] || reuse=(--reuse-data)
  if ((ours_ranks > 0)); then
    # The state first (once), then ours as ranks from it.
    if ((${#reuse[@]} == 0)); then
      "$peer" "${peer_args[@]}" --data "$workdir/state.data" --steps 1 --trace-every 0 >/dev/null \
        2>"$workdir/chute.err" || { cat "$workdir/chute.err" >&2; die "chute-lammps-peer failed"; }
    fi
    OMP_NUM_THREADS=1 mpirun --allow-run-as-root -np "$ours_ranks" "$BUILD_DIR/bench/chute-mpi-peer" \
      --data "$workdir/state.data" --theta "$theta" --law "$law" --mu "$mu" --steps "$steps" \
      --trace-every "$thermo_every" >"$workdir/chute.$1.out" 2>"$workdir/chute.err" ||
      { cat "$workdir/chute.err" >&2; die "chute-mpi-peer failed"; }
    return
  fi
  # Threads bound to cores, as mpirun binds LAMMPS' ranks (Open MPI binds
  # each rank to a core for -np <= 2); OMP_PROC_BIND from the caller wins.
  OMP_NUM_THREADS=$np OMP_PROC_BIND=${OMP_PROC_BIND:-true} "$peer" "${peer_args[@]}" --data "$workdir/state.data" --trace-every "$thermo_every" \
    "${reuse[@]}" >"$workdir/chute.$1.out" 2>"$workdir/chute.err" ||
    { cat "$workdir/chute.err" >&2; die "chute-lammps-peer failed"; }
}

# Argument: round.
run_lammps() {
  write_lammps_input "$workdir/state.data" "$theta" "$steps" >"$workdir/in.chute"
  local lmp_cmd=(lmp)
  ((np == 1)) || lmp_cmd=(mpirun --allow-run-as-root -np "$np" lmp)
  (cd "$workdir" && OMP_NUM_THREADS=1 "${lmp_cmd[@]}" -in in.chute -log "log.$1.lammps" -screen none) ||
    { tail -20 "$workdir/log.$1.lammps" >&2; die "LAMMPS failed (log: $workdir/log.$1.lammps)"; }
}

# One round's figures as "mobile ours_rate ours_s lammps_s atoms". Argument: round.
round_figures() {
  local chute_line loop_line
  chute_line=$(grep '^chute ' "$workdir/chute.$1.out") || die "no chute line in $workdir/chute.$1.out"
  loop_line=$(grep '^Loop time of' "$workdir/log.$1.lammps") || die "no 'Loop time' line in $workdir/log.$1.lammps"
  # LAMMPS: "Loop time of X on P procs for S steps with M atoms"
  echo "$(field particles "$chute_line") $(field particle_steps_per_s "$chute_line") $(field seconds "$chute_line")" \
    "$(awk '{print $4, $(NF-1)}' <<<"$loop_line")"
}

report() {
  local r
  for ((r = 1; r <= repeat; r++)); do round_figures "$r"; done |
    awk -v s="$steps" -v np="$np" -v repeat="$repeat" -v ours_ranks="$ours_ranks" '{
      m = $1; ours = $2; lammps = m * s / $4; atoms = $5
      if (repeat > 1) printf "round %d: chute %.4g, lammps %.4g particle-steps/s, ratio %.3f\n", NR, ours, lammps, ours / lammps
      if (ours > best_ours) { best_ours = ours; best_ours_s = $3 }
      if (lammps > best_lammps) { best_lammps = lammps; best_lammps_s = $4 }
    } END {
      of = repeat > 1 ? sprintf(", best of %d", repeat) : ""
      printf "mobile particles %d (LAMMPS has %d atoms with the base); rates count mobile particles only\n", m, atoms
      how = ours_ranks > 0 ? sprintf("%d MPI ranks of 1 thread", ours_ranks) : sprintf("OMP_NUM_THREADS=%d", np)
      printf "chute : %.4g particle-steps/s (%.3f s for %d steps, %s%s)\n", best_ours, best_ours_s, s, how, of
      printf "lammps: %.4g particle-steps/s (%.3f s for %d steps, %d MPI proc%s)\n", best_lammps, best_lammps_s, s, np, of
      printf "ratio chute/lammps: %.3f\n", best_ours / best_lammps
    }'
  local chute_line
  chute_line=$(grep '^chute ' "$workdir/chute.1.out")
  echo "mean v_x of the mobile particles (step, chute, lammps, chute - lammps):"
  awk 'NR == FNR { ours[$1] = $2; next } ($1 in ours) { printf "  %7d  %.12f  %.12f  %+.3e\n", $1, ours[$1], $2, ours[$1] - $2 }' \
    <(echo "0 $(field mean_vx_start "$chute_line")"; sed -n 's/^trace step=\([0-9]*\) mean_vx=\(.*\)/\1 \2/p' "$workdir/chute.1.out") \
    <(lammps_trace "$workdir/log.1.lammps")
}

main() {
  parse_args "$@"
  peer="$BUILD_DIR/bench/chute-lammps-peer"
  [[ -x $peer ]] || die "$peer not found: build the target chute-lammps-peer first (BUILD_DIR=$BUILD_DIR)"
  command -v lmp >/dev/null || die "lmp (LAMMPS) not found"
  ((np == 1)) || command -v mpirun >/dev/null || die "mpirun not found (needed for --np $np)"
  workdir=${workdir:-$BUILD_DIR/compare_lammps}
  mkdir -p "$workdir"
  workdir=$(cd "$workdir" && pwd)  # LAMMPS runs inside it
  if [[ -n $data_file ]]; then
    [[ -f $data_file ]] || die "--data: no file '$data_file'"
    cp "$data_file" "$workdir/state.data"
  fi
  local r
  for ((r = 1; r <= repeat; r++)); do
    run_ours "$r"
    run_lammps "$r"
  done
  report
  echo "files: $workdir (state.data, in.chute, log.<round>.lammps, chute.<round>.out)"
}

main "$@"
