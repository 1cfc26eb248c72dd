#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Side-by-side benchmark of the Couette mixer: the scene of configs/bench/mixer_couette.toml
# (24 carriers of 100 um, 24 JKR agglomerates of 20 primaries of 5 um, the inner cylinder turning
# at 400 rpm, gravity, bottom and top plates) in admix (`admix mix`) and in LAMMPS (Debian `lmp`,
# bench/mixer/lammps/in.couette: pair_style granular jkr, fix wall/gran/region on a rotating
# cylinder region, static outer cylinder and plates, a fixed box), one thread each, same dt and
# step count, both starting from the same configuration.
#
# How both start from the same particles: admix fills and settles the cell (10 ms under gravity)
# and drives it; a checkpoint is written at the drive's first sample (0.1 ms into the drive) and
# the preparing run is stopped there. Every timed admix run resumes from that checkpoint
# (`admix mix --resume`, whose particle_steps_per_s counts only the resumed steps), and LAMMPS
# starts from the snapshot admix took at that step (positions, velocities, radii; spins zero),
# converted by bench/mixer/h5_to_lammps.py. Only the sheared phase is timed: LAMMPS's loop time
# of its one `run`, admix's time inside World::run over the resumed drive (samples of the blend
# metrics between runs excluded). Contact histories (tangential springs) do not carry over to
# LAMMPS; its JKR contacts form again from the overlaps at the first step.
#
# Settings are scanned by giving several: each admix setting is "skin:watch_shell" in m
# ("auto" for the engine's default: skin 0.4 r_min = 1 um, watch shell min(3 skin, r_min - skin)),
# each LAMMPS setting "skin:style" (style bin or multi). In each of REPS rounds every setting of
# both codes runs once, LAMMPS and admix alternating; rates are medians over the rounds. The
# summary gives the best of each code, their ratio, and the equal-skin ratio (admix's best
# setting against LAMMPS's best style at admix's skin, when that LAMMPS setting is in the list).
#
# Usage: bench/mixer/couette_vs_lammps.sh
# Environment: BUILD_DIR (default build-bench), ADMIX (a binary to use instead of building one), OUT_DIR (default /tmp/admix_mixer_bench),
#              REPS (default 3), CONFIG (default configs/bench/mixer_couette.toml; relative paths are
#              taken from the directory the script is started in),
#              ADMIX_SETTINGS (default "auto:auto"), LAMMPS_SETTINGS (default "1e-6:bin", the fastest
#              style here; BENCHMARKS.md "Mixers" has the scan),
#              FRESH=1 to prepare the checkpoints again (they are kept in OUT_DIR per setting).
# Throughput is particle-steps per wall second of the timed phase; on a shared machine the CPU
# share of each process is printed too (LAMMPS: its "% CPU use"; admix: the process's CPU time
# over its wall time, /usr/bin/time -v) and the ratio per CPU second is given beside the wall one.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
HERE="$ROOT/bench/mixer"
BUILD_DIR="${BUILD_DIR:-$ROOT/build-bench}"
OUT_DIR="${OUT_DIR:-/tmp/admix_mixer_bench}"
REPS="${REPS:-3}"
CONFIG="${CONFIG:-$ROOT/configs/bench/mixer_couette.toml}"
read -r -a A_SET <<< "${ADMIX_SETTINGS:-auto:auto}"
read -r -a L_SET <<< "${LAMMPS_SETTINGS:-1e-6:bin}"
FRESH="${FRESH:-0}"
PY=/usr/bin/python3
export OMP_NUM_THREADS=1
RHO_C=1540; RHO_D=1500   # carrier and drug densities of the config

command -v lmp > /dev/null || { echo "couette_vs_lammps: LAMMPS (lmp) not found; scripts/setup.sh installs it" >&2; exit 1; }
[ -f "$CONFIG" ] || { echo "couette_vs_lammps: config $CONFIG not found" >&2; exit 1; }
mkdir -p "$OUT_DIR"
# admix runs from its setting's folder under OUT_DIR: every path it is given is made absolute here,
# relative to the directory the script was started from.
CONFIG="$(realpath "$CONFIG")"
OUT_DIR="$(realpath "$OUT_DIR")"
ADMIX="${ADMIX:-}"
if [ -z "$ADMIX" ]; then
  echo "== building admix in $BUILD_DIR"
  if [ ! -f "$BUILD_DIR/build.ninja" ]; then
    cmake -S "$ROOT" -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release > "$OUT_DIR/cmake.log"
  fi
  cmake --build "$BUILD_DIR" --target admix -j2 > "$OUT_DIR/build.log"
  ADMIX="$BUILD_DIR/admix"
fi
[ -x "$ADMIX" ] || { echo "couette_vs_lammps: admix binary $ADMIX not found" >&2; exit 1; }
ADMIX="$(realpath "$ADMIX")"

json_field() { $PY -c "import json,sys; print(json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])[sys.argv[2]])" "$1" "$2"; }
peak_mb() { awk -F': ' '/Maximum resident set size/ {printf "%.1f", $2 / 1024}' "$1"; }
cpu_share() { awk -F': ' '/User time/ {u=$2} /System time/ {s=$2} /Elapsed/ {n=split($2,a,":"); w=0; for(i=1;i<=n;i++) w=w*60+a[i]} END {printf "%.3f", (u+s)/w}' "$1"; }
median() { $PY -c "import statistics,sys; print(statistics.median(float(x) for x in sys.argv[1:]))" "$@"; }
tag_of() { echo "$1" | tr ':' '_'; }

# --set arguments of one admix setting.
admix_args() {
  local skin="${1%%:*}" watch="${1##*:}"
  local a=()
  [ "$skin" != auto ] && a+=(--set "mixer.skin=$skin")
  [ "$watch" != auto ] && a+=(--set "mixer.watch_shell=$watch")
  echo "${a[@]}"
}

# Checkpoint at the first sample of the drive for one admix setting (the config hash includes
# skin and watch shell, so each setting has its own): run with a checkpoint after every sample,
# stop the run as soon as the first one is on disk.
prepare() {
  local s="$1" d="$OUT_DIR/admix_$(tag_of "$1")"
  mkdir -p "$d"
  if [ "$FRESH" != 1 ] && [ -f "$d/start.ckpt" ]; then return; fi
  echo "== preparing the admix checkpoint for setting $s (fill, 10 ms settling, first 0.1 ms of the drive)"
  rm -f "$d/prep.h5" "$d/prep.h5.ckpt"
  # shellcheck disable=SC2046
  ( cd "$d" && exec "$ADMIX" mix "$CONFIG" --threads 1 -q $(admix_args "$s") --set mixer.checkpoint_every=1 \
      -o "$d/prep.h5" > "$d/prep.out" 2>&1 ) &
  local pid=$!
  $PY - "$d/prep.h5.ckpt" "$pid" << 'PYEOF'
import os, signal, sys, time
path, pid = sys.argv[1], int(sys.argv[2])
while not os.path.exists(path):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        sys.exit("couette_vs_lammps: the preparing admix run ended without a checkpoint")
    time.sleep(0.005)
os.kill(pid, signal.SIGSTOP)
PYEOF
  cp "$d/prep.h5.ckpt" "$d/start.ckpt"
  kill -KILL "$pid" 2> /dev/null || true
  wait "$pid" 2> /dev/null || true
}

for s in "${A_SET[@]}"; do prepare "$s"; done

run_admix() {  # setting, round -> appends to the setting's rate file
  local s="$1" d="$OUT_DIR/admix_$(tag_of "$1")"
  # shellcheck disable=SC2046
  ( cd "$d" && /usr/bin/time -v "$ADMIX" mix "$CONFIG" --threads 1 --json -q $(admix_args "$s") --resume "$d/start.ckpt" \
      -o "$d/run.h5" > "$d/run.json" 2> "$d/run.time" )
  local rate cpu
  rate=$(json_field "$d/run.json" particle_steps_per_s)
  cpu=$(cpu_share "$d/run.time")
  echo "$rate $cpu $(peak_mb "$d/run.time")" >> "$d/rates.txt"
  echo "   admix  $s: $rate particle-steps/s (CPU share $cpu)"
}

# LAMMPS data from admix's snapshot at the resume step (the first setting's first run).
first="$OUT_DIR/admix_$(tag_of "${A_SET[0]}")"
for s in "${A_SET[@]}"; do rm -f "$OUT_DIR/admix_$(tag_of "$s")/rates.txt"; done
echo "== admix ${A_SET[0]}: first run (writes the snapshot LAMMPS starts from)"
run_admix "${A_SET[0]}"
rm -f "$first/rates.txt"   # a warm-up: not counted
read -r _ STEP0 _ N < <($PY "$HERE/h5_to_lammps.py" "$first/run.h5" 1 "$OUT_DIR/couette.data" $RHO_C $RHO_D)
STEP1=$($PY -c "import h5py,sys; print(int(h5py.File(sys.argv[1])['particles/mix/position/step'][-1]))" "$first/run.h5")
STEPS=$((STEP1 - STEP0))
DT=$(json_field "$first/run.json" dt_s)
read -r RI RO H OMEGA < <($PY - "$first/run.h5" << 'PYEOF'
import h5py, sys
f = h5py.File(sys.argv[1], "r")
w = {f["mix/walls"][k]["name"][()].decode(): f["mix/walls"][k] for k in f["mix/walls"]}
print(float(w["inner"]["radius_m"][()]), float(w["outer"]["radius_m"][()]), float(w["top"]["point_m"][()][2]),
      float(w["inner"]["angular_velocity_rad_s"][()]))
PYEOF
)
echo "   $N particles, timed phase: steps $STEP0 -> $STEP1 ($STEPS steps), dt $DT s, Ri $RI Ro $RO H $H omega $OMEGA"

run_lammps() {
  local s="$1" d="$OUT_DIR/lammps_$(tag_of "$1")"
  local skin="${1%%:*}" style="${1##*:}"
  mkdir -p "$d"
  ( cd "$d" && /usr/bin/time -v lmp -in "$HERE/lammps/in.couette" -var data "$OUT_DIR/couette.data" -var steps "$STEPS" \
      -var dt "$DT" -var skin "$skin" -var nstyle "$style" -var omega "$OMEGA" -var Ri "$RI" -var Ro "$RO" -var H "$H" \
      -log "$d/log.lammps" > "$d/lammps.out" 2> "$d/lammps.time" )
  local loop pct
  loop=$(grep "^Loop time of" "$d/lammps.out" | tail -1 | awk '{print $4}')
  pct=$(grep "% CPU use" "$d/lammps.out" | tail -1 | awk '{sub("%", "", $1); print $1}')
  local rate
  rate=$($PY -c "print($N * $STEPS / $loop)")
  echo "$rate $($PY -c "print($pct / 100.0)") $(peak_mb "$d/lammps.time")" >> "$d/rates.txt"
  echo "   LAMMPS $s: $rate particle-steps/s (CPU $pct %, $(grep 'Neighbor list builds' "$d/lammps.out" | awk '{print $5}') list builds)"
}
for s in "${L_SET[@]}"; do rm -f "$OUT_DIR/lammps_$(tag_of "$s")/rates.txt"; done

for rep in $(seq "$REPS"); do
  echo "== round $rep of $REPS"
  na=${#A_SET[@]}; nl=${#L_SET[@]}; nmax=$(( na > nl ? na : nl ))
  for k in $(seq 0 $((nmax - 1))); do
    [ "$k" -lt "$nl" ] && run_lammps "${L_SET[$k]}"
    [ "$k" -lt "$na" ] && run_admix "${A_SET[$k]}"
  done
done

echo
echo "Couette mixer, timed phase of $STEPS steps, $N particles, dt $DT s; $(date -u '+%F %H:%M UTC'), $(uname -n),"
echo "one thread each; medians of $REPS rounds (rates of the rounds in brackets)"
$PY - "$OUT_DIR" "${#A_SET[@]}" "${A_SET[@]}" "${L_SET[@]}" << 'PYEOF'
import statistics, sys
out, na = sys.argv[1], int(sys.argv[2])
A, L = sys.argv[3:3 + na], sys.argv[3 + na:]
def rows(code, s):
    lines = open(f"{out}/{code}_{s.replace(':', '_')}/rates.txt").read().split("\n")
    vals = [tuple(map(float, l.split())) for l in lines if l.strip()]
    return vals
def med(v, i): return statistics.median(x[i] for x in v)
res = {}
print("| code | setting (skin:watch / skin:style) | particle-steps/s (wall) | per CPU-s | CPU share | peak RSS MB |")
print("|---|---|---|---|---|---|")
for code, sets in (("lammps", L), ("admix", A)):
    for s in sets:
        v = rows(code, s)
        r, c = med(v, 0), med(v, 1)
        res[(code, s)] = (r, statistics.median(x[0] / x[1] for x in v))
        print(f"| {'LAMMPS' if code == 'lammps' else 'admix'} | {s} | {r:.3e} ({', '.join('%.3g' % x[0] for x in v)}) | "
              f"{res[(code, s)][1]:.3e} | {c:.2f} | {med(v, 2):.1f} |")
ba = max(A, key=lambda s: res[("admix", s)][0])
bl = max(L, key=lambda s: res[("lammps", s)][0])
ra, rl = res[("admix", ba)], res[("lammps", bl)]
print(f"best admix {ba}, best LAMMPS {bl}: admix / LAMMPS = {ra[0] / rl[0]:.2f} (wall), {ra[1] / rl[1]:.2f} (CPU)")
skin_a = ba.split(":")[0]
if skin_a == "auto": skin_a = "1e-6"
same = [s for s in L if float(s.split(":")[0]) == float(skin_a)]
if same:
    bs = max(same, key=lambda s: res[("lammps", s)][0])
    rs = res[("lammps", bs)]
    print(f"equal skin {skin_a} m: admix {ba} / LAMMPS {bs} = {ra[0] / rs[0]:.2f} (wall), {ra[1] / rs[1]:.2f} (CPU)")
PYEOF
