#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Wall times of the dispersion configs on multisphere carriers against the spherical-carrier
# config as the baseline, run side by side: REPS rounds of sphere.toml, roughness.toml and
# site_energy.toml, each with --threads 2. Prints "<config> <round> <wall s> <user s>" lines and
# keeps each run's JSON line in OUT/<config>_<round>.json.
# Usage: bench/dispersion/multisphere_runs.sh ADMIX OUT [REPS]
set -euo pipefail
admix=$1
out=$2
reps=${3:-3}
mkdir -p "$out"
for r in $(seq 1 "$reps"); do
  for c in sphere roughness site_energy; do
    /usr/bin/time -f "%e %U" -o "$out/${c}_$r.time" \
      "$admix" dispersion "configs/dispersion/$c.toml" --threads 2 --json --quiet -o "$out/${c}_$r.h5" \
      > "$out/${c}_$r.json"
    echo "$c $r $(cat "$out/${c}_$r.time")"
  done
done
