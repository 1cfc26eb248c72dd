#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Side-by-side benchmark of the anchor impact scenes (docs/peer_codes.md): a JKR
# agglomerate of 480 (24.5 um lattice sphere) or 3912 (49 um) primaries of 5 um shot at 3 m/s at a
# frozen 100 um sphere, dt 5 ns, 20000 impact steps, one thread each, in LAMMPS (Debian `lmp`,
# bench/dem/lammps/in.impact) and admix (configs/bench/impact_<n>.toml).
# Each code is first scanned over its own settings (one run each): LAMMPS over its neighbour skin
# and neighbour style (bin, multi), admix over its skin and watch shell. Then, per scene, REPS
# alternating runs at an equal skin (SKIN in both, LAMMPS bin) and REPS alternating runs of each
# code at its best setting of the scan. Prints both settings, both rates (particle-steps per CPU
# second of the impact phase, primaries x steps / time of that phase), the best-against-best
# ratio and the equal-skin ratio; and, for the best-against-best runs, peak memory (maximum
# resident set, /usr/bin/time -v), damage ratio, capture ratio and largest fragment of both codes,
# all computed by the same definitions from start/final particle dumps
# (bench/dem/lammps/dump_metrics.cpp), under each code's own break distance (LAMMPS 0.48 delta_C,
# admix delta_C), plus admix's own metrics from its contact list.
#
# Usage: bench/dem/impact_vs_lammps.sh [478|3912 ...]     (default: both)
# Environment: BUILD_DIR (default build-bench), OUT_DIR (default /tmp/admix_impact_bench),
#              LAMMPS_BOUND (m: shrink-wrapped box, the default; f: fixed box wide enough for the
#              whole run, very slow in this LAMMPS version, see BENCHMARKS.md),
#              LAMMPS_SKINS (m, default "2.5e-7 5e-7 1e-6 1.5e-6 2e-6 3e-6"),
#              LAMMPS_STYLES (default "bin multi"),
#              ADMIX_SKINS (m, default "2.5e-7 5e-7 1e-6"), ADMIX_WATCH (m or auto, default "auto 0"),
#              SCAN_LIMIT (a LAMMPS scan run longer than this x the fastest so far, plus 30 s, is
#              stopped; default 3),
#              REPS (alternating runs of both codes per comparison, default 3; rates are medians),
#              SKIN (the equal skin of both codes in m, default 2.5e-7 as the configs),
#              WATCH (admix's watch shell at the equal skin, m; default: the engine's automatic 3 x skin),
#              BEFORE_BUILD_DIR (a build of an earlier commit, with admix built: its runs alternate with
#              the others at each compared setting, and its median rate and after / before are printed).
# Rates are per CPU second (LAMMPS: its "% CPU use" times the loop time; admix: the thread's CPU
# clock), since on a shared machine other processes take cores; wall rates are printed beside them.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build-bench}"
OUT_DIR="${OUT_DIR:-/tmp/admix_impact_bench}"
LAMMPS_BOUND="${LAMMPS_BOUND:-m}"
LAMMPS_SKINS="${LAMMPS_SKINS:-2.5e-7 5e-7 1e-6 1.5e-6 2e-6 3e-6}"
LAMMPS_STYLES="${LAMMPS_STYLES:-bin multi}"
ADMIX_SKINS="${ADMIX_SKINS:-2.5e-7 5e-7 1e-6}"
ADMIX_WATCH="${ADMIX_WATCH:-auto 0}"
SCAN_LIMIT="${SCAN_LIMIT:-3}"
REPS="${REPS:-3}"
SKIN="${SKIN:-2.5e-7}"
WATCH="${WATCH:-}"
BEFORE_BUILD_DIR="${BEFORE_BUILD_DIR:-}"
SCENES=("$@")
[ ${#SCENES[@]} -eq 0 ] && SCENES=(478 3912)
PY=/usr/bin/python3
export OMP_NUM_THREADS=1

command -v lmp > /dev/null || { echo "impact_vs_lammps: LAMMPS (lmp) not found; scripts/setup.sh installs it" >&2; exit 1; }
mkdir -p "$OUT_DIR"
# The runs start in their scene's folder under OUT_DIR: the folders are made absolute here,
# relative to the directory the script was started from.
OUT_DIR="$(realpath "$OUT_DIR")"
BUILD_DIR="$(realpath -m "$BUILD_DIR")"
if [ -n "$BEFORE_BUILD_DIR" ]; then
  [ -x "$BEFORE_BUILD_DIR/admix" ] || { echo "impact_vs_lammps: no admix in BEFORE_BUILD_DIR $BEFORE_BUILD_DIR" >&2; exit 1; }
  BEFORE_BUILD_DIR="$(realpath "$BEFORE_BUILD_DIR")"
fi

echo "== building admix in $BUILD_DIR"
if [ ! -f "$BUILD_DIR/build.ninja" ]; then
  cmake -S "$ROOT" -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release > "$OUT_DIR/cmake.log"
fi
cmake --build "$BUILD_DIR" --target admix admix_dem_scenes -j2 > "$OUT_DIR/build.log"
c++ -std=c++20 -O2 -I"$ROOT" -isystem /usr/include/eigen3 "$ROOT/bench/dem/lammps/dump_metrics.cpp" \
  "$BUILD_DIR/dem_micro/libadmix_dem_scenes.a" -o "$OUT_DIR/dump_metrics"

# Material of the scenes (as in the LAMMPS input and the admix configs).
E=1e8; NU=0.3; GAMMA=0.02

# Field of `Key: value` lines of /usr/bin/time -v.
peak_mb() { awk -F': ' '/Maximum resident set size/ {printf "%.1f", $2 / 1024}' "$1"; }
json_field() { $PY -c "import json,sys; print(json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])[sys.argv[2]])" "$1" "$2"; }

# admix's first and last snapshot as LAMMPS-style dumps (type = species + 1).
h5_to_dumps() {
  $PY - "$1" "$2" "$3" << 'PYEOF'
import sys, h5py
h5, start, final = sys.argv[1:4]
with h5py.File(h5, "r") as f:
    g = f["particles/impact_0000"]
    pos = g["position/value"][()]
    rad = g["radius"][()]
    sp = g["species"][()]
for path, frame, fine_only in ((start, 0, True), (final, -1, False)):
    rows = [k for k in range(len(rad)) if not (fine_only and sp[k] != 0)]
    with open(path, "w") as out:
        out.write("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n%d\n" % len(rows))
        out.write("ITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n-1 1\nITEM: ATOMS id type radius x y z\n")
        for k in rows:
            x = pos[frame, k]
            out.write("%d %d %.10g %.10g %.10g %.10g\n" % (k + 1, sp[k] + 1, rad[k], x[0], x[1], x[2]))
PYEOF
}

# One LAMMPS run of scene $n at skin $1 and neighbour style $2, stopped after $3 s (0: never);
# sets L_CPU (particle-steps per CPU-s of the impact phase, "" when stopped), L_WALL, L_BUILDS.
run_lammps() {
  local skin=$1 style=$2 limit=$3
  local args=(-var R_agg "$R" -var outdir "$D" -var bound "$LAMMPS_BOUND" -var nstyle "$style" -var skin "$skin")
  [ "$LAMMPS_BOUND" = m ] && args+=(-var L "$L")
  L_CPU=""; L_WALL=""; L_BUILDS=""
  local tl=()
  [ "$limit" != 0 ] && tl=(timeout "$limit")
  if ! ( cd "$D" && "${tl[@]}" /usr/bin/time -v lmp -in "$ROOT/bench/dem/lammps/in.impact" "${args[@]}" \
        -log "$D/log.lammps" > "$D/lammps.out" 2> "$D/lammps.time" ); then
    return 0
  fi
  local loop nf steps pct
  loop=$(grep "^Loop time of" "$D/lammps.out" | tail -1 | awk '{print $4}')
  nf=$(awk '/^ADMIX_BENCH impact/ {print $4}' "$D/lammps.out")
  steps=$(awk '/^ADMIX_BENCH impact/ {print $6}' "$D/lammps.out")
  pct=$(grep "% CPU use" "$D/lammps.out" | tail -1 | awk '{sub("%", "", $1); print $1}')
  L_WALL=$($PY -c "print($nf * $steps / $loop)")
  L_CPU=$($PY -c "print($nf * $steps / ($loop * $pct / 100.0))")
  L_BUILDS=$(grep "Neighbor list builds" "$D/lammps.out" | tail -1 | awk '{print $5}')
}
# One admix run at skin $1 and watch shell $2 (auto: the engine's own), of the build in $3
# (default BUILD_DIR); sets A_CPU, A_WALL.
run_admix() {
  local set=(--set "impact.skin=$1")
  [ "$2" != auto ] && set+=(--set "impact.watch_shell=$2")
  ( cd "$D" && /usr/bin/time -v "${3:-$BUILD_DIR}/admix" impact "$ROOT/configs/bench/impact_$n.toml" --threads 1 --json -q \
      "${set[@]}" -o "$D/admix_$n.h5" > "$D/admix.json" 2> "$D/admix.time" )
  A_WALL=$(json_field "$D/admix.json" particle_steps_per_s)
  A_CPU=$(json_field "$D/admix.json" particle_steps_per_cpu_s)
}
median() { $PY -c "import statistics,sys; print(statistics.median(float(x) for x in sys.argv[1:]))" "$@"; }
fmt() { $PY -c "import sys; print('%.3e' % float(sys.argv[1]))" "$1"; }

# REPS alternating runs of the two codes at the given settings; sets M_L, M_A (median CPU rates),
# M_LW, M_AW (wall), M_RATIO (median of the per-run ratios), M_RUNS (the ratios).
alternate() {
  local lskin=$1 lstyle=$2 askin=$3 awatch=$4
  local lr=() la=() lw=() aw=() rr=() br=()
  for rep in $(seq "$REPS"); do
    if [ -n "$BEFORE_BUILD_DIR" ]; then
      run_admix "$askin" "$awatch" "$BEFORE_BUILD_DIR"
      br+=("$A_CPU")
      echo "   run $rep: admix before ($BEFORE_BUILD_DIR) $(fmt "$A_CPU")"
    fi
    run_lammps "$lskin" "$lstyle" 0
    run_admix "$askin" "$awatch"
    lr+=("$L_CPU"); lw+=("$L_WALL"); la+=("$A_CPU"); aw+=("$A_WALL")
    rr+=("$($PY -c "print('%.2f' % ($A_CPU / $L_CPU))")")
    echo "   run $rep: LAMMPS $(fmt "$L_CPU") (skin $lskin, $lstyle, $L_BUILDS builds)  admix $(fmt "$A_CPU") (skin $askin, watch $awatch)  ratio ${rr[-1]}"
  done
  M_L=$(median "${lr[@]}"); M_A=$(median "${la[@]}"); M_LW=$(median "${lw[@]}"); M_AW=$(median "${aw[@]}")
  M_RATIO=$(median "${rr[@]}"); M_RUNS="${rr[*]}"
  if [ -n "$BEFORE_BUILD_DIR" ]; then
    echo "   admix before $(fmt "$(median "${br[@]}")"), after $(fmt "$M_A"): after / before $($PY -c "print('%.3f' % ($M_A / $(median "${br[@]}")))")"
  fi
}

declare -a TABLE SUMMARY
for n in "${SCENES[@]}"; do
  case "$n" in
    478) R=24.5e-6 ;;
    3912) R=49e-6 ;;
    *) echo "impact_vs_lammps: unknown scene $n (478 or 3912)" >&2; exit 2 ;;
  esac
  D="$OUT_DIR/$n"; mkdir -p "$D"
  # Smallest box holding agglomerate and target at the start; shrink-wrapping grows it.
  L=$($PY -c "print(2*$R + 2*50e-6 + 2e-6)")

  # 1. Each code's own settings, one run each. A LAMMPS setting that takes more than
  # SCAN_LIMIT x the fastest run so far is stopped (neighbor multi on the shrink-wrapped box can
  # take ten times as long) and listed as such.
  l_best=""; l_best_skin=""; l_best_style=""; l_best_secs=""
  for style in $LAMMPS_STYLES; do
    for skin in $LAMMPS_SKINS; do
      limit=0
      [ -n "$l_best_secs" ] && limit=$($PY -c "print(int($SCAN_LIMIT * $l_best_secs) + 30)")
      t0=$(date +%s.%N)
      run_lammps "$skin" "$style" "$limit"
      secs=$($PY -c "print($(date +%s.%N) - $t0)")
      if [ -z "$L_CPU" ]; then
        echo "== scan LAMMPS $n: skin $skin $style: stopped after ${limit} s"
        continue
      fi
      echo "== scan LAMMPS $n: skin $skin $style: $(fmt "$L_CPU") particle-steps/CPU-s ($L_BUILDS builds, $(printf %.1f "$secs") s)"
      if [ -z "$l_best" ] || $PY -c "import sys; sys.exit(0 if $L_CPU > $l_best else 1)"; then
        l_best=$L_CPU; l_best_skin=$skin; l_best_style=$style; l_best_secs=$secs
      fi
    done
  done
  a_best=""; a_best_skin=""; a_best_watch=""
  for skin in $ADMIX_SKINS; do
    for watch in $ADMIX_WATCH; do
      run_admix "$skin" "$watch"
      echo "== scan admix $n: skin $skin watch $watch: $(fmt "$A_CPU") particle-steps/CPU-s"
      if [ -z "$a_best" ] || $PY -c "import sys; sys.exit(0 if $A_CPU > $a_best else 1)"; then
        a_best=$A_CPU; a_best_skin=$skin; a_best_watch=$watch
      fi
    done
  done

  # 2. Equal skin (SKIN in both codes, LAMMPS bin, admix's automatic watch shell), then each at
  # its best, REPS alternating runs each; the best-against-best runs come last, so the metrics
  # and memory below are theirs (the runs are deterministic).
  echo "== scene $n, equal skin $SKIN m: $REPS alternating runs"
  alternate "$SKIN" bin "$SKIN" "${WATCH:-auto}"
  e_ratio=$M_RATIO; e_runs=$M_RUNS; e_l=$M_L; e_a=$M_A
  echo "== scene $n, best against best (LAMMPS skin $l_best_skin $l_best_style, admix skin $a_best_skin watch $a_best_watch): $REPS alternating runs"
  alternate "$l_best_skin" "$l_best_style" "$a_best_skin" "$a_best_watch"
  ratio=$M_RATIO
  l_rate=$M_LW; l_cpu_rate=$M_L; a_rate=$M_AW; a_cpu_rate=$M_A
  SUMMARY+=("| $n | $l_best_skin m, $l_best_style | $(fmt "$M_L") | $a_best_skin m, watch $a_best_watch | $(fmt "$M_A") | **$ratio** ($M_RUNS) | $(fmt "$e_l") | $(fmt "$e_a") | $e_ratio ($e_runs) |")

  l_mem=$(peak_mb "$D/lammps.time")
  "$OUT_DIR/dump_metrics" "$D/lammps_start.dump" "$D/lammps_final.dump" $E $NU $GAMMA lammps > "$D/lammps_metrics.json"
  "$OUT_DIR/dump_metrics" "$D/lammps_start.dump" "$D/lammps_final.dump" $E $NU $GAMMA admix > "$D/lammps_metrics_admixgap.json"
  l_n=$(awk '/^ADMIX_BENCH impact/ {print $4}' "$D/lammps.out")
  a_n=$(json_field "$D/admix.json" n_primaries)
  a_mem=$(peak_mb "$D/admix.time")
  h5_to_dumps "$D/admix_$n.h5" "$D/admix_start.dump" "$D/admix_final.dump"
  "$OUT_DIR/dump_metrics" "$D/admix_start.dump" "$D/admix_final.dump" $E $NU $GAMMA admix > "$D/admix_metrics.json"
  "$OUT_DIR/dump_metrics" "$D/admix_start.dump" "$D/admix_final.dump" $E $NU $GAMMA lammps > "$D/admix_metrics_lammpsgap.json"

  TABLE+=("$($PY - "$n" "$l_n" "$a_n" "$l_rate" "$a_rate" "$ratio" "$l_mem" "$a_mem" "$l_cpu_rate" "$a_cpu_rate" "$D" << 'PYEOF'
import json, sys
n, ln, an, lr, ar, ratio, lm, am, lc, ac, d = sys.argv[1:12]
def j(p): return json.loads(open(p).read().strip().splitlines()[-1])
L, La, A, Al, Aj = (j(d + "/" + f) for f in ("lammps_metrics.json", "lammps_metrics_admixgap.json", "admix_metrics.json",
                                            "admix_metrics_lammpsgap.json", "admix.json"))
print(f"| {n} | LAMMPS | {ln} | {float(lr):.3e} | {float(lc):.3e} | | {lm} | {L['damage_ratio']:.3f} ({La['damage_ratio']:.3f}) | "
      f"{L['capture_ratio']:.3f} ({La['capture_ratio']:.3f}) | {L['largest_fragment']:.3f} ({La['largest_fragment']:.3f}) | "
      f"{L['n_fragments']} | {L['contacts_start']} |")
print(f"| {n} | admix | {an} | {float(ar):.3e} | {float(ac):.3e} | {ratio} | {am} | {A['damage_ratio']:.3f} ({Al['damage_ratio']:.3f}) "
      f"[{Aj['damage_ratio_mean']:.3f}] | {A['capture_ratio']:.3f} ({Al['capture_ratio']:.3f}) [{Aj['capture_ratio_mean']:.3f}] | "
      f"{A['largest_fragment']:.3f} ({Al['largest_fragment']:.3f}) [{Aj['largest_fragment_mean']:.3f}] | "
      f"{A['n_fragments']} | {A['contacts_start']} |")
PYEOF
)")
done

echo
echo "Impact phase, one thread each; $(date -u +%F), $(uname -n), commit $(git -C "$ROOT" rev-parse --short HEAD), LAMMPS box $LAMMPS_BOUND;"
echo "medians of $REPS alternating runs, particle-steps per CPU second (ratio: median of the per-run ratios)"
echo "| primaries | LAMMPS best setting | LAMMPS | admix best setting | admix | best / best | LAMMPS at $SKIN m | admix at $SKIN m | equal-skin ratio |"
echo "|---|---|---|---|---|---|---|---|---|"
for row in "${SUMMARY[@]}"; do echo "$row"; done
echo
echo "The best-against-best runs: metrics from dumps with the code's own break gap (other code's gap in parentheses); [admix contact list]"
echo "| primaries | code | N | particle-steps/s (wall) | particle-steps/CPU-s | admix/LAMMPS (CPU) | peak RSS MB | damage ratio | capture ratio | largest fragment | fragments | C_0 |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for row in "${TABLE[@]}"; do echo "$row"; done
