#!/usr/bin/env bash
# A shell loop over `lapsim run --set`, as teams script it: lap time against mass.
# (`lapsim sweep --vary mass_kg=250:320:10` does the same on all cores in one command.)
# Uses $LAPSIM if set, else builds the release binary (honouring CARGO_TARGET_DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${LAPSIM:-}" ]; then
  cargo build --release --quiet
  LAPSIM="${CARGO_TARGET_DIR:-target}/release/lapsim"
fi
echo "mass_kg,lap_time_s"
for m in 250 260 270 280 290 300 310 320; do
  t=$("$LAPSIM" run --set "mass_kg=$m" --no-plots --out "${TMPDIR:-/tmp}/lapsim-mass-$m" --format json |
      sed -n 's/.*"lap_time_s": \([0-9.]*\).*/\1/p')
  echo "$m,$t"
done
