#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The effect of the choices that keep configs/mix/couette_small.toml small (its header lists
# them) on the blend metrics and the collision statistics: the shipped config and one variant per
# choice, each changed from the shipped config by --set alone, the same seeds, one thread each:
#   shipped      drug E 10 MPa, 60 carriers, 60 agglomerates of 20 primaries, 0.25 mm gap and
#                height, carrier-carrier work of adhesion 1e-4 J/m^2 (free-flowing carriers)
#   carrier_cohesive  carrier-carrier work of adhesion 0.01 J/m^2 (Bond number 150: the carriers
#                set into rafts while settling)
#   drug_E100    drug E 100 MPa (the impact scenes' stiffness; time step sqrt(10) smaller)
#   load_half    30 agglomerates instead of 60 (half the drug)
#   prim_10      agglomerates of 10 primaries instead of 20 (same agglomerate count)
#   sparse_cell  the wider, taller cell of the first small batch (0.5-0.95 mm, 0.3 mm high) with
#                24 carriers and 24 agglomerates: the load lies on the bottom plate
# Prints per variant: particles, dt, steps, CPU seconds, and at the end of the drive M, SAC, free
# drug fraction, damage ratio, St, the carrier-wall and carrier-carrier collision rates per carrier
# and the agglomerate-carrier impact rate (all from `admix mix --json`), then M(t) of each.
#
# Usage: bench/mixer/couette_choices.sh
# Environment: ADMIX (the admix binary; default build/admix), OUT_DIR (default
#              /tmp/admix_couette_choices), MIX_TIME (drive, default "10 ms"; the config's is 130 ms),
#              SETTLE_TIME (default: the config's 10 ms), VARIANTS (default: all six, in the order
#              above), ANALYSE_ONLY=1 (print the tables from the results already in OUT_DIR).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
ADMIX="${ADMIX:-$ROOT/build/admix}"
OUT_DIR="${OUT_DIR:-/tmp/admix_couette_choices}"
MIX_TIME="${MIX_TIME:-10 ms}"
VARIANTS="${VARIANTS:-shipped carrier_cohesive drug_E100 load_half prim_10 sparse_cell}"
CFG="$ROOT/configs/mix/couette_small.toml"
PY=/usr/bin/python3
mkdir -p "$OUT_DIR"

variant_set() {
  case "$1" in
    shipped) ;;
    carrier_cohesive) echo 'carrier.work_of_adhesion="0.01 J/m^2"' ;;
    drug_E100) echo 'primary.youngs_modulus="100 MPa"' ;;
    load_half) echo 'load.agglomerates=30' ;;
    prim_10) echo 'agglomerate.n_primaries=10' ;;
    sparse_cell) printf '%s\n' 'couette.inner_radius="0.5 mm"' 'couette.outer_radius="0.95 mm"' \
                   'couette.height="0.3 mm"' 'carrier.count=24' 'load.agglomerates=24' ;;
    *) echo "couette_choices: unknown variant '$1'" >&2; exit 2 ;;
  esac
}

for v in $VARIANTS; do
  [ "${ANALYSE_ONLY:-0}" = 1 ] && break
  args=(--set "mixer.mix_time=\"$MIX_TIME\"" --set 'mixer.sample_interval="1 ms"' --set 'mixer.snapshot_interval="0 ms"')
  [ -n "${SETTLE_TIME:-}" ] && args+=(--set "mixer.settle_time=\"$SETTLE_TIME\"")
  while IFS= read -r s; do [ -n "$s" ] && args+=(--set "$s"); done < <(variant_set "$v")
  echo "== $v: ${args[*]}"
  ( cd "$OUT_DIR" && /usr/bin/time -v "$ADMIX" mix "$CFG" --threads 1 --json -q "${args[@]}" -o "$OUT_DIR/$v.h5" \
      > "$OUT_DIR/$v.json" 2> "$OUT_DIR/$v.time" )
done

$PY - "$OUT_DIR" $VARIANTS << 'PYEOF'
import json, re, sys
import h5py
out, variants = sys.argv[1], sys.argv[2:]
def cpu_s(path):
    t = open(path).read()
    u = float(re.search(r"User time \(seconds\): ([0-9.]+)", t).group(1))
    s = float(re.search(r"System time \(seconds\): ([0-9.]+)", t).group(1))
    return u + s
rows, series = [], {}
for v in variants:
    try:
        j = json.loads(open(f"{out}/{v}.json").read().strip().splitlines()[-1])
    except (OSError, IndexError, ValueError):
        print(f"{v}: no result in {out}")
        continue
    rows.append((v, j, cpu_s(f"{out}/{v}.time")))
    with h5py.File(f"{out}/{v}.h5", "r") as f:
        g = f["observables/mix/mixing_index"]
        series[v] = (g["time"][:], g["value"][:])
print("| variant | particles | dt s | steps | CPU s | M | SAC % | free drug | D_r | St | carrier-wall /s | carrier-carrier /s | agglomerate-carrier /s | regime |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for v, j, c in rows:
    print(f"| {v} | {j['n_particles']} | {j['dt_s']:.3g} | {j['steps']} | {c:.0f} | {j['final_mixing_index']:.3f} | "
          f"{j['final_sac_percent']:.2f} | {j['final_free_fraction']:.3f} | {j['final_damage_ratio']:.3f} | "
          f"{j['stokes_number']:.3g} | {j['carrier_wall_rate_hz']:.1f} | {j['carrier_collision_rate_hz']:.1f} | "
          f"{j['agglomerate_impact_rate_hz']:.1f} | {j['regime']} |")
print()
for v, (t, m) in series.items():
    print(f"M(t) {v}: " + ", ".join(f"{ti * 1e3:.0f} ms {mi:.3f}" for ti, mi in zip(t, m)))
PYEOF
