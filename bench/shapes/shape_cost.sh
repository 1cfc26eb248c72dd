#!/bin/sh
# SPDX-License-Identifier: MIT
# Builds and runs the carrier shape-cost benchmark (bench/shapes/shape_cost.cpp): the 8 factorial
# carriers at three resolutions, one thread; prints a Markdown table (see BENCHMARKS.md).
# Usage: bench/shapes/shape_cost.sh [build_dir] [seed]   (build_dir: Release, admix_dem_shapes built)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build}
seed=${2:-2026}
cmake --build "$build" --target admix_dem_shapes
exe="$build/shape_cost"
c++ -std=c++20 -O3 -DNDEBUG -fopenmp -I"$root" -isystem /usr/include/eigen3 "$here/shape_cost.cpp" \
  "$build/dem_micro/libadmix_dem_shapes.a" -lgsl -lgslcblas -lgmp -lmpfr -o "$exe"
OMP_NUM_THREADS=1 "$exe" "$seed"
