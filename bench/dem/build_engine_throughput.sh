#!/bin/sh
# SPDX-License-Identifier: MIT
# Builds bench/dem/engine_throughput.cpp into <build_dir>/engine_throughput against that build's
# engine library and the headers of its own sources (its CMakeCache.txt), so that the benchmark
# matches the library it links. Used by engine_throughput.sh, omp_threads.sh, watch_shell.sh.
# Usage: bench/dem/build_engine_throughput.sh build_dir   (Release)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$1
cmake --build "$build" --target admix_dem_engine
src=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$build/CMakeCache.txt")
c++ -std=c++20 -O3 -DNDEBUG -fopenmp -I"${src:-$root}" -isystem /usr/include/eigen3 "$here/engine_throughput.cpp" \
  "$build/dem_micro/libadmix_dem_engine.a" "$build/dem_micro/libadmix_dem_contact.a" -o "$build/engine_throughput"
