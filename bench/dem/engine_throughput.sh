#!/bin/sh
# SPDX-License-Identifier: MIT
# Builds and runs the engine micro-benchmark (bench/dem/engine_throughput.cpp) on the 478- and
# 3912-fine JKR impact scenes, one thread, then the 3912 scene on 2 threads.
# Usage: bench/dem/engine_throughput.sh [build_dir]   (build_dir has admix_dem_engine built, Release)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build}
cmake --build "$build" --target admix_dem_engine
exe="$build/engine_throughput"
# The headers of the build's own sources (its CMakeCache.txt), so that the benchmark matches the
# library it links.
src=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$build/CMakeCache.txt")
c++ -std=c++20 -O3 -DNDEBUG -fopenmp -I"${src:-$root}" -isystem /usr/include/eigen3 "$here/engine_throughput.cpp" \
  "$build/dem_micro/libadmix_dem_engine.a" "$build/dem_micro/libadmix_dem_contact.a" -o "$exe"
echo "== 478-class scene (R_agg 24.5 um), 1 thread"
"$exe" 24.5e-6 20000 1
echo "== 3912-class scene (R_agg 49 um), 1 thread"
"$exe" 49e-6 20000 1
echo "== 3912-class scene, 2 threads"
"$exe" 49e-6 20000 2
