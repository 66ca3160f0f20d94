#!/usr/bin/env bash
# A shell loop over `lapsim run --set`, as teams script it: lap time against mass.
# (`lapsim sweep --vary mass_kg=250:320:10` does the same on all cores in one command.)
set -euo pipefail
cd "$(dirname "$0")/.."
lapsim=${LAPSIM:-target/release/lapsim}
[ -x "$lapsim" ] || cargo build --release --quiet
echo "mass_kg,lap_time_s"
for m in 250 260 270 280 290 300 310 320; do
  t=$("$lapsim" run --set "mass_kg=$m" --no-plots --out "${TMPDIR:-/tmp}/lapsim-mass-$m" --format json |
      sed -n 's/.*"lap_time_s": \([0-9.]*\).*/\1/p')
  echo "$m,$t"
done
