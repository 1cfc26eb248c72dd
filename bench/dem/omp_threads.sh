#!/bin/sh
# SPDX-License-Identifier: MIT
# One against two OpenMP threads on the engine micro-benchmark (bench/dem/engine_throughput.cpp),
# alternating: the 3912-class scene (R_agg 49 um, STEPS impact steps, default 20000) REPS times
# (default 3), and unless BIG=0 a 98 um agglomerate (31817 particles, 2000 impact steps) twice.
# The benchmark lowers parallel_min_particles to 1000, so both scenes take the OpenMP path with 2
# threads. With a second build directory (an earlier build) each round runs its benchmark and this
# build's alternately at each thread count, and the medians of both are printed with the ratios.
# Prints the load average before and after: on a shared machine the result depends on it.
# Usage: bench/dem/omp_threads.sh [build_dir [before_build_dir]]   (Release; engine_throughput is
#        built in each unless NO_BUILD=1 and it is there)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build}
before=${2:-}
REPS=${REPS:-3}
STEPS=${STEPS:-20000}
BIG=${BIG:-1}
for b in "$build" $before; do
  if [ "${NO_BUILD:-0}" = 1 ] && [ -x "$b/engine_throughput" ]; then continue; fi
  "$here/build_engine_throughput.sh" "$b"
done
out=$(mktemp)
echo "nproc $(nproc) load $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq "$REPS"); do
  for t in 1 2; do
    for b in $before "$build"; do
      tag=this; [ "$b" = "$build" ] || tag=before
      line=$("$b/engine_throughput" 49e-6 "$STEPS" $t | grep impact)
      rate=$(echo "$line" | awk '{for (i = 1; i < NF; i++) if ($(i + 1) == "p-steps/s") {print $i; exit}}')
      echo "3912 $tag $t $rate" >> "$out"
      echo "3912 $tag threads $t: $line  (load $(cut -d' ' -f1 /proc/loadavg))"
    done
  done
done
if [ "$BIG" = 1 ]; then
  for r in 1 2; do
    for t in 1 2; do
      for b in $before "$build"; do
        tag=this; [ "$b" = "$build" ] || tag=before
        echo "31k $tag threads $t: $("$b/engine_throughput" 98e-6 2000 $t | grep impact)"
      done
    done
  done
fi
echo "load $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" << 'PYEOF'
import collections, statistics, sys
r = collections.defaultdict(list)
for line in open(sys.argv[1]):
    scene, tag, t, rate = line.split()
    r[(tag, t)].append(float(rate))
for tag in ("before", "this"):
    if (tag, "1") not in r:
        continue
    a, b = statistics.median(r[(tag, "1")]), statistics.median(r[(tag, "2")])
    rounds = ", ".join(f"{y / x:.2f}" for x, y in zip(r[(tag, "1")], r[(tag, "2")]))
    print(f"3912 {tag}: 1 thread {a:.3e}, 2 threads {b:.3e} particle-steps/s (wall, medians); 2 / 1 = {b / a:.2f} (rounds {rounds})")
if ("before", "1") in r:
    for t in ("1", "2"):
        print(f"3912 this / before at {t} thread(s): {statistics.median(r[('this', t)]) / statistics.median(r[('before', t)]):.3f}")
PYEOF
rm -f "$out"
