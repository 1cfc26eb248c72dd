#!/bin/sh
# SPDX-License-Identifier: MIT
# Where the time of the anchor impacts goes: instruction counts per function of the impact phase
# (valgrind --tool=callgrind, limited to run_impact_phase of bench/dem/engine_throughput.cpp, so
# relaxation and set-up are not counted; repeatable whatever the load).
# Usage: bench/dem/profile_impact.sh build_dir [R_agg_m=24.5e-6] [impact_steps=3000] [skin_m=2.5e-7]
#        (build_dir: a Release build; OUT_DIR, default /tmp/admix_profile, receives the raw files)
# Prints the instruction counts of the top functions (self; the pair loop's law is inlined into
# World::stage_contact_forces, the integration into stage_kick_kick_drift).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=$1
R=${2:-24.5e-6}
steps=${3:-3000}
skin=${4:-2.5e-7}
out=${OUT_DIR:-/tmp/admix_profile}
mkdir -p "$out"
"$here/build_engine_throughput.sh" "$build" > /dev/null
exe="$build/engine_throughput"
tag=$(echo "$R" | tr -d '.-')
valgrind --tool=callgrind "--toggle-collect=run_impact_phase*" --callgrind-out-file="$out/callgrind.$tag" \
  "$exe" "$R" "$steps" 1 0.05 "$skin" > "$out/callgrind.$tag.log" 2>&1
echo "== callgrind, impact phase of $R m, $steps steps, skin $skin m"
grep -E "^impact" "$out/callgrind.$tag.log"
callgrind_annotate "$out/callgrind.$tag" 2> /dev/null | grep -E "^ *[0-9,]+ " | head -12 | cut -c1-150
