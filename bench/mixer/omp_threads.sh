#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# One against two OpenMP threads on a Couette mixer of 10^4 particles and more
# (configs/bench/mixer_omp.toml: 100 carriers, 500 agglomerates of 20 primaries, 10100
# particles; SCALE=k multiplies carriers and agglomerates by k). The same run with --threads 1
# and --threads 2, alternating, REPS rounds; particle_steps_per_s of `admix mix --json` (time
# inside World::run over the settling and the drive) and its median; the speed-up is the ratio of
# the medians (and of each round). The engine's parallel path starts at 4000 particles; both
# thread counts give the same bits (the speed-up is not bought with a different trajectory: the
# final positions of the two runs are compared).
# With BEFORE set (an earlier build's admix), each round runs that binary and ADMIX alternately at
# each thread count (earlier 1, this 1, earlier 2, this 2; the order reversed every other round),
# and the table gives both builds' rates, their speed-ups, and whether the two builds end in the
# same positions.
# With PAIRED=1, each round also runs two one-thread runs of ADMIX at the same moment (independent
# processes, no synchronisation): their summed rate over the round's one-thread rate is what this
# machine gives two independent jobs of this scene, the ceiling for the threads' speed-up.
# With CONFIG set (another mixer config, e.g. configs/mix/couette_small.toml) that scene runs as
# it is (SCALE is not applied); MIX_TIME, SETTLE_TIME and SAMPLE_INTERVAL shorten it.
#
# Usage: bench/mixer/omp_threads.sh
# Environment: BUILD_DIR (default build-bench), ADMIX (a binary to use instead of building one), OUT_DIR (default /tmp/admix_mixer_omp), REPS (3),
#              SCALE (1), THREADS (the second thread count, default 2), BEFORE (an earlier admix), PAIRED (0), CONFIG, MIX_TIME,
#              SETTLE_TIME and SAMPLE_INTERVAL (override the config's, e.g. '"0.1 ms"').
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build-bench}"
OUT_DIR="${OUT_DIR:-/tmp/admix_mixer_omp}"
REPS="${REPS:-3}"
SCALE="${SCALE:-1}"
THREADS="${THREADS:-2}"
BEFORE="${BEFORE:-}"
PAIRED="${PAIRED:-0}"
PY=/usr/bin/python3
mkdir -p "$OUT_DIR"
ADMIX="${ADMIX:-}"
if [ -z "$ADMIX" ]; then
  cmake --build "$BUILD_DIR" --target admix -j2 > "$OUT_DIR/build.log"
  ADMIX="$BUILD_DIR/admix"
fi
CONFIG="${CONFIG:-}"
SET=()
if [ -z "$CONFIG" ]; then
  CONFIG="$ROOT/configs/bench/mixer_omp.toml"
  SET=(--set "carrier.count=$((100 * SCALE))" --set "load.agglomerates=$((500 * SCALE))")
fi
CONFIG="$(cd "$(dirname "$CONFIG")" && pwd)/$(basename "$CONFIG")"
[ -n "${MIX_TIME:-}" ] && SET+=(--set "mixer.mix_time=$MIX_TIME")
[ -n "${SETTLE_TIME:-}" ] && SET+=(--set "mixer.settle_time=$SETTLE_TIME")
[ -n "${SAMPLE_INTERVAL:-}" ] && SET+=(--set "mixer.sample_interval=$SAMPLE_INTERVAL")
json_field() { $PY -c "import json,sys; print(json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])[sys.argv[2]])" "$1" "$2"; }

echo "nproc $(nproc) load $(cut -d' ' -f1-3 /proc/loadavg)"
builds=(this)
[ -n "$BEFORE" ] && builds=(before this)
RATES="$OUT_DIR/rates.txt"
: > "$RATES"
: > "$OUT_DIR/paired.txt"
for rep in $(seq "$REPS"); do
  runs=()
  for t in 1 "$THREADS"; do for b in "${builds[@]}"; do runs+=("$b:$t"); done; done
  if [ $((rep % 2)) = 0 ]; then  # reverse every other round
    rev=(); for ((k = ${#runs[@]} - 1; k >= 0; k--)); do rev+=("${runs[k]}"); done; runs=("${rev[@]}")
  fi
  for run in "${runs[@]}"; do
    b=${run%%:*}; t=${run##*:}
    exe=$ADMIX; [ "$b" = before ] && exe=$BEFORE
    tag="${b}_$t"
    ( cd "$OUT_DIR" && /usr/bin/time -v "$exe" mix "$CONFIG" --threads "$t" --json -q \
        "${SET[@]}" -o "$OUT_DIR/omp_$tag.h5" > "$OUT_DIR/omp_$tag.json" 2> "$OUT_DIR/omp_$tag.time" )
    rate=$(json_field "$OUT_DIR/omp_$tag.json" particle_steps_per_s)
    cpu=$(awk -F': ' '/Percent of CPU/ {print $2}' "$OUT_DIR/omp_$tag.time")
    echo "$rep $b $t $rate $cpu" >> "$RATES"
    echo "   round $rep, $b, $t thread(s): $rate particle-steps/s, $(json_field "$OUT_DIR/omp_$tag.json" n_particles) particles," \
      "$(json_field "$OUT_DIR/omp_$tag.json" steps) steps, M $(json_field "$OUT_DIR/omp_$tag.json" final_mixing_index)," \
      "CPU $cpu, load $(cut -d' ' -f1 /proc/loadavg)"
  done
  if [ "$PAIRED" = 1 ]; then
    for k in a b; do
      ( cd "$OUT_DIR" && "$ADMIX" mix "$CONFIG" --threads 1 --json -q \
          "${SET[@]}" -o "$OUT_DIR/omp_paired_$k.h5" > "$OUT_DIR/omp_paired_$k.json" ) &
    done
    wait
    ra=$(json_field "$OUT_DIR/omp_paired_a.json" particle_steps_per_s)
    rb=$(json_field "$OUT_DIR/omp_paired_b.json" particle_steps_per_s)
    echo "$rep paired 1 $ra $rb" >> "$OUT_DIR/paired.txt"
    echo "   round $rep, two one-thread runs at once: $ra and $rb particle-steps/s, load $(cut -d' ' -f1 /proc/loadavg)"
  fi
done
echo "load $(cut -d' ' -f1-3 /proc/loadavg)"
$PY - "$RATES" "$THREADS" "$OUT_DIR/paired.txt" << 'PYEOF'
import collections, statistics, sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
paired = [l.split() for l in open(sys.argv[3]) if l.strip()]
T = sys.argv[2]
rate = collections.defaultdict(dict)
cpu = collections.defaultdict(dict)
for rep, b, t, r, c in rows:
    rate[(b, t)][int(rep)] = float(r)
    cpu[(b, t)][int(rep)] = c
builds = [b for b in ("before", "this") if (b, "1") in rate]
print(f"| round | " + " | ".join(f"{b}, 1 thread (CPU) | {b}, {T} threads (CPU) | {b} {T} / 1" for b in builds) + " |")
print("|---" * (1 + 3 * len(builds)) + "|")
for rep in sorted(rate[(builds[0], "1")]):
    cells = []
    for b in builds:
        a, c = rate[(b, "1")][rep], rate[(b, T)][rep]
        cells += [f"{a:.3g} ({cpu[(b, '1')][rep]})", f"{c:.3g} ({cpu[(b, T)][rep]})", f"{c / a:.2f}"]
    print(f"| {rep} | " + " | ".join(cells) + " |")
cells = []
med = {}
for b in builds:
    a, c = statistics.median(rate[(b, "1")].values()), statistics.median(rate[(b, T)].values())
    med[b] = (a, c)
    cells += [f"{a:.3g}", f"{c:.3g}", f"**{c / a:.2f}**"]
print(f"| median | " + " | ".join(cells) + " |")
for b in builds:
    a, c = med[b]
    print(f"{b}: 1 thread {a:.3e}, {T} threads {c:.3e} particle-steps/s (medians); speed-up {c / a:.2f}")
if len(builds) == 2:
    print(f"this against before (medians): 1 thread {med['this'][0] / med['before'][0]:.3f}x, "
          f"{T} threads {med['this'][1] / med['before'][1]:.3f}x")
if paired:
    # Two independent one-thread runs at once: their summed rate over the round's one-thread run.
    ratios = [(float(a) + float(b)) / rate[("this", "1")][int(rep)] for rep, _, _, a, b in paired]
    print("two one-thread runs at once, summed rate / one run alone: rounds " +
          ", ".join(f"{x:.2f}" for x in ratios) + f"; median {statistics.median(ratios):.2f}")
PYEOF
$PY - "$OUT_DIR" "$THREADS" "${builds[@]}" << 'PYEOF'
import h5py, numpy as np, sys
out, T, builds = sys.argv[1], sys.argv[2], sys.argv[3:]
def final(tag):
    with h5py.File(f"{out}/omp_{tag}.h5", "r") as f:
        return f["particles/mix/position/value"][-1]
ref = final("this_1")
for tag in [f"this_{T}"] + [f"before_{t}" for t in ("1", T) if "before" in builds]:
    a = final(tag)
    print(f"final positions this_1 against {tag}: " + ("identical" if np.array_equal(ref, a) else
          f"differ (largest {np.abs(ref - a).max():.3g} m)"))
PYEOF
