#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# What storing each finished impact costs a sweep, and what shards + merge cost against one run.
#  1. The journal: one impact sweep (CONFIG, default the quickstart: 80 primaries, 3 speeds x 4
#     directions) run by BASE (an admix built without the journal: the single write at the end)
#     and by NEW, alternately, RUNS times each, one thread; wall and CPU (user + sys) seconds,
#     medians. With valgrind, the instruction counts of both on a 30-primary sweep (repeatable
#     whatever the load).
#  2. Shards: the same sweep as N shards run one after another, then `admix merge`, against one run
#     (all by NEW, one thread); the merged file is compared with the single run's.
# Usage (from the repository root):
#   BASE=/tmp/admix-base NEW=build/admix bench/sweep/journal_and_shards.sh [RUNS] [N]   (SKIP_CALLGRIND=1: wall and CPU only)
set -euo pipefail
BASE=${BASE:?an admix binary without the journal}
NEW=${NEW:-build/admix}
RUNS=${1:-5}
N=${2:-3}
CONFIG=${CONFIG:-configs/quickstart.toml}
OUT=${OUT_DIR:-/tmp/bench_sweep}
mkdir -p "$OUT"
rm -f "$OUT"/*.h5 "$OUT"/*.ckpt "$OUT"/times.txt

# "wall cpu" of one command (GNU time), its output discarded.
timed() { /usr/bin/time -f "%e %U %S" "$@" 2>&1 >/dev/null | tail -1 | awk '{print $1, $2 + $3}'; }

for r in $(seq "$RUNS"); do
  echo "base $(timed "$BASE" impact "$CONFIG" -o "$OUT/base.h5" --threads 1 --quiet)" >> "$OUT/times.txt"
  echo "new $(timed "$NEW" impact "$CONFIG" -o "$OUT/new.h5" --threads 1 --quiet)" >> "$OUT/times.txt"
done
for r in $(seq "$RUNS"); do
  for i in $(seq 0 $((N - 1))); do
    echo "shard$i $(timed "$NEW" impact "$CONFIG" --shard "$i/$N" -o "$OUT/shard_$i.h5" --threads 1 --quiet)" >> "$OUT/times.txt"
  done
  shards=()
  for i in $(seq 0 $((N - 1))); do shards+=("$OUT/shard_$i.h5"); done
  rm -f "$OUT/merged.h5"
  echo "merge $(timed "$NEW" merge "$OUT/merged.h5" "${shards[@]}" --quiet)" >> "$OUT/times.txt"
done

/usr/bin/python3 - "$OUT" "$N" <<'PY'
import sys, statistics, h5py, numpy as np
out, n = sys.argv[1], int(sys.argv[2])
rows = {}
for line in open(f"{out}/times.txt"):
    k, w, c = line.split()
    rows.setdefault(k, []).append((float(w), float(c)))
med = {k: (statistics.median(w for w, _ in v), statistics.median(c for _, c in v)) for k, v in rows.items()}
for k in sorted(med):
    print(f"{k:8s} runs {len(rows[k])}  wall median {med[k][0]:.2f} s  cpu median {med[k][1]:.2f} s")
print(f"journal: new/base wall {med['new'][0] / med['base'][0]:.3f}, cpu {med['new'][1] / med['base'][1]:.3f}")
shard_cpu = sum(med[f'shard{i}'][1] for i in range(n))
shard_wall = sum(med[f'shard{i}'][0] for i in range(n))
print(f"{n} shards one after another: wall {shard_wall:.2f} s, cpu {shard_cpu:.2f} s "
      f"({shard_cpu / med['new'][1]:.3f} x one run); merge wall {med['merge'][0]:.2f} s, cpu {med['merge'][1]:.2f} s")
payload = sum(len(h5py.File(f"{out}/shard_{i}.h5")["/shard/outcomes"]) for i in range(n))
print(f"outcome bytes of the sweep (what the journal appends): {payload}")
def datasets(f):
    names = []
    f.visititems(lambda k, v: names.append(k) if isinstance(v, h5py.Dataset) else None)
    return names
timing = {"wall_s", "engine_seconds", "engine_cpu_seconds", "particle_steps_per_s", "build_s", "impacts_s"}
def val(d):
    v = d[()]
    if isinstance(v, np.ndarray):
        return list(v.ravel()) if v.dtype.kind == "O" else v.tobytes()
    return v if isinstance(v, bytes) else np.asarray(v).tobytes()
a, b = h5py.File(f"{out}/new.h5"), h5py.File(f"{out}/merged.h5")
diff = [k for k in datasets(a) if k.split("/")[-1] not in timing and (k not in b or val(a[k]) != val(b[k]))]
print(f"merged against one run: {len(datasets(a))} datasets, {len(diff)} differ (timings aside){': ' + ', '.join(diff) if diff else ''}")
PY

if [ -z "${SKIP_CALLGRIND:-}" ] && command -v valgrind > /dev/null; then
  SMALL=(--set agglomerate.n_primaries=30 --set agglomerate.max_steps=30000 --set 'impact.speeds=[0.5, 4.0]'
         --set impact.n_directions=4 --set impact.max_steps=8000 --set impact.check_interval=1000 --set impact.stable_checks=2)
  for bin in BASE NEW; do
    valgrind --tool=callgrind --callgrind-out-file="$OUT/callgrind.$bin" "${!bin}" impact "$CONFIG" "${SMALL[@]}" \
      -o "$OUT/cg_$bin.h5" --threads 1 --quiet 2>&1 | grep -E "Collected" | sed "s/^/$bin /"
  done
fi
