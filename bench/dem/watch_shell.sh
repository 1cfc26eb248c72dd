#!/bin/sh
# SPDX-License-Identifier: MIT
# Rebuilds and throughput against the watch shell (WorldOptions::watch_shell) on the 478-class
# impact of bench/dem/engine_throughput.cpp, one thread: skin 0.25 um (the benchmark configs)
# and the automatic skin (1 um), shells from none to 6 skins, REPS rounds alternating.
# Usage: bench/dem/watch_shell.sh [build_dir]   (build_dir has admix_dem_engine built, Release)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build}
reps=${REPS:-3}
"$here/build_engine_throughput.sh" "$build"
exe="$build/engine_throughput"
for r in $(seq "$reps"); do
  for shell in 0 2.5e-7 5e-7 7.5e-7 1e-6 1.5e-6; do
    printf "round %s skin 2.5e-7 shell %-7s " "$r" "$shell"
    "$exe" 24.5e-6 20000 1 0.05 2.5e-7 "$shell" | awk '/^impact/ {print $14, "p-steps/cpu-s", $16, $17}'
  done
  for shell in 0 5e-7 1e-6 1.5e-6 3e-6; do
    printf "round %s skin auto    shell %-7s " "$r" "$shell"
    "$exe" 24.5e-6 20000 1 0.05 0 "$shell" | awk '/^impact/ {print $14, "p-steps/cpu-s", $16, $17}'
  done
done
