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
cmake --build "$build" --target admix_dem_engine
exe="$build/engine_throughput"
# The headers of the build's own sources (its CMakeCache.txt), so that the benchmark matches the
# library it links.
src=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$build/CMakeCache.txt")
c++ -std=c++20 -O3 -DNDEBUG -fopenmp -I"${src:-$root}" -isystem /usr/include/eigen3 "$here/engine_throughput.cpp" \
  "$build/dem_micro/libadmix_dem_engine.a" "$build/dem_micro/libadmix_dem_contact.a" -o "$exe"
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
