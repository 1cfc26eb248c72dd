#!/bin/sh
# SPDX-License-Identifier: MIT
# One against two OpenMP threads on the engine micro-benchmark (bench/dem/engine_throughput.cpp),
# alternating: the 3912-class scene (R_agg 49 um, 20000 impact steps) three times, and a
# 98 um agglomerate (31817 particles, 2000 impact steps) twice. The benchmark lowers
# parallel_min_particles to 1000, so both scenes take the OpenMP path with 2 threads.
# Prints the load average before and after: on a shared machine the result depends on it.
# Usage: bench/dem/omp_threads.sh [build_dir]   (build_dir has admix_dem_engine built, Release)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build}
"$here/build_engine_throughput.sh" "$build"
exe="$build/engine_throughput"
echo "nproc $(nproc) load $(cut -d' ' -f1-3 /proc/loadavg)"
for r in 1 2 3; do
  for t in 1 2; do echo "3912 threads $t: $("$exe" 49e-6 20000 $t | grep impact)"; done
done
for r in 1 2; do
  for t in 1 2; do echo "31k threads $t: $("$exe" 98e-6 2000 $t | grep impact)"; done
done
echo "load $(cut -d' ' -f1-3 /proc/loadavg)"
