#!/bin/sh
# SPDX-License-Identifier: MIT
# Builds and runs the engine micro-benchmark (bench/dem/engine_throughput.cpp) on the 478- and
# 3912-fine JKR impact scenes, one thread, then the 3912 scene on 2 threads.
# Usage: bench/dem/engine_throughput.sh [build_dir]   (build_dir has admix_dem_engine built, Release)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build}
"$here/build_engine_throughput.sh" "$build"
exe="$build/engine_throughput"
echo "== 478-class scene (R_agg 24.5 um), 1 thread"
"$exe" 24.5e-6 20000 1
echo "== 3912-class scene (R_agg 49 um), 1 thread"
"$exe" 49e-6 20000 1
echo "== 3912-class scene, 2 threads"
"$exe" 49e-6 20000 2
