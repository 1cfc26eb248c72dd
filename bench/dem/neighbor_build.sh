#!/bin/sh
# SPDX-License-Identifier: MIT
# Builds bench/dem/neighbor_build.cpp against the engine library of each build directory given
# and runs it on the 478-class scene (24.5 um agglomerate, 20000 impact steps, a frame every 20
# steps, best of 5), alternating the builds three times. Equal checksums: identical lists.
# Usage: bench/dem/neighbor_build.sh build_dir [build_dir ...]   (admix_dem_engine built, Release;
# each build's own sources are found from its CMakeCache.txt)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
for build in "$@"; do
  src=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$build/CMakeCache.txt")
  cmake --build "$build" --target admix_dem_engine >/dev/null
  c++ -std=c++20 -O3 -DNDEBUG -fopenmp -I"$src" -isystem /usr/include/eigen3 "$here/neighbor_build.cpp" \
    "$build/dem_micro/libadmix_dem_engine.a" "$build/dem_micro/libadmix_dem_contact.a" -o "$build/neighbor_build"
done
for round in 1 2 3; do
  for build in "$@"; do
    echo "$build: $("$build/neighbor_build" 24.5e-6 20000 20 5)"
  done
done
