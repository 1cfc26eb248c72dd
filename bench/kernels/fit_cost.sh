#!/bin/sh
# SPDX-License-Identifier: MIT
# Builds and runs the kernel-fitting benchmark (bench/kernels/fit_cost.cpp); prints Markdown
# tables (see BENCHMARKS.md). Usage: bench/kernels/fit_cost.sh [build_dir] [seed] [width_replicates]
# (build_dir: a Release build where admix_kernels_fit is built). Threads: OMP_NUM_THREADS.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build}
seed=${2:-2026}
reps=${3:-40}
cmake --build "$build" --target admix_kernels_fit
exe="$build/fit_cost"
c++ -std=c++20 -O3 -DNDEBUG -fopenmp -I"$root" -isystem /usr/include/eigen3 "$here/fit_cost.cpp" \
  "$build/kernels_fit/libadmix_kernels_fit.a" -o "$exe"
"$exe" "$seed" "$reps"
