#!/bin/sh
# SPDX-License-Identifier: MIT
# One engine against another on the anchor impacts (bench/dem/engine_throughput.cpp, impact
# phase, skin 0.25 um, automatic watch shell): the two builds' runs alternate, ROUNDS times per
# scene, and the median particle-steps per CPU second of each and their ratio are printed (on a
# shared machine CPU time is the steadier clock, and alternation spreads the load over both).
# With CALLGRIND=1 the instruction counts of the impact phase (3000 steps of the 478 scene, 600
# of the 3912 scene) of both are printed first: repeatable whatever the load.
# Usage: bench/dem/engine_before_after.sh before_build_dir after_build_dir [rounds=5] [scenes="24.5e-6 49e-6"]
#        (Release builds; IMPACT_STEPS, default 20000, steps of the timed runs)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
before=$1
after=$2
rounds=${3:-5}
scenes=${4:-24.5e-6 49e-6}
steps=${IMPACT_STEPS:-20000}
out=${OUT_DIR:-/tmp/admix_before_after}
mkdir -p "$out"
for b in "$before" "$after"; do "$here/build_engine_throughput.sh" "$b" > "$out/build.log" 2>&1; done

if [ "${CALLGRIND:-0}" = 1 ]; then
  for R in $scenes; do
    cg_steps=3000
    [ "$R" = 49e-6 ] && cg_steps=600
    for b in "$before" "$after"; do
      valgrind --tool=callgrind "--toggle-collect=run_impact_phase*" --callgrind-out-file="$out/cg.out" \
        "$b/engine_throughput" "$R" "$cg_steps" 1 0.05 2.5e-7 > "$out/cg.log" 2>&1
      total=$(callgrind_annotate "$out/cg.out" 2> /dev/null | sed -n 's/^ *\([0-9,]*\) .*PROGRAM TOTALS.*/\1/p' | tr -d ,)
      pairs=$(callgrind_annotate "$out/cg.out" 2> /dev/null | grep -E "pair_forces|stage_contact_forces" | head -1 | sed 's/^ *\([0-9,]*\) .*/\1/' | tr -d ,)
      echo "callgrind $R m, $cg_steps steps, $b: impact phase $total instructions, pair loop $pairs"
    done
  done
fi

median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : 0.5 * (a[NR / 2] + a[NR / 2 + 1])}'; }
for R in $scenes; do
  : > "$out/before.$R"
  : > "$out/after.$R"
  : > "$out/ratio.$R"
  i=0
  while [ "$i" -lt "$rounds" ]; do
    rb=$("$before/engine_throughput" "$R" "$steps" 1 0.05 2.5e-7 | awk '/^impact/ {for (i = 2; i <= NF; ++i) if ($i == "p-steps/cpu-s") print $(i - 1)}')
    ra=$("$after/engine_throughput" "$R" "$steps" 1 0.05 2.5e-7 | awk '/^impact/ {for (i = 2; i <= NF; ++i) if ($i == "p-steps/cpu-s") print $(i - 1)}')
    echo "$rb" >> "$out/before.$R"
    echo "$ra" >> "$out/after.$R"
    awk -v a="$ra" -v b="$rb" 'BEGIN {printf "%.4f\n", a / b}' >> "$out/ratio.$R"
    echo "round $i, $R m: before $rb, after $ra p-steps/cpu-s"
    i=$((i + 1))
  done
  echo "== $R m, $rounds rounds of $steps impact steps: before $(median < "$out/before.$R"), after $(median < "$out/after.$R") p-steps/cpu-s; after / before (median of the per-round ratios) $(median < "$out/ratio.$R")"
done
