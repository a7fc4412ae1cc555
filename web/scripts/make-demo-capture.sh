#!/usr/bin/env bash
# The simulated device's captures (public/sim/demo-capture*.log), written by the firmware's
# device simulator from seeded simulated throws, so the demo runs the real device core's bytes.
# Four throws that differ in speed, release angle (each seed is another movement) and clipping
# (the third at +-8 g clips; the fourth is a BMI270), so two simulated throws are never the same
# number. Every one carries SPEC 4.1's reserved device_id ffffffffffff: the server stores their
# throws as simulated and keeps them out of bests, trends and the leaderboard.
# Run from anywhere after `make firmware` (or cmake --build build/firmware --target moladis-devsim).
# The e2e runner regenerates them into a temporary folder and checks the committed files are
# byte-identical.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
OUT_DIR="${1:-$ROOT/web/public/sim}"
DEVSIM="${MOLADIS_DEVSIM:-$ROOT/build/firmware/moladis-devsim}"
SIMULATED_DEVICE_ID=ffffffffffff
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
mkdir -p "$OUT_DIR"
# name seed release_speed_mps sensor
while read -r name seed speed sensor; do
  "$ROOT/.venv/bin/moladis" simulate --seed "$seed" --release-speed-mps "$speed" --sensor "$sensor" \
    --out "$TMP/$name.csv" --truth "$TMP/$name-truth.csv" >/dev/null
  "$DEVSIM" "$TMP/$name.csv" --mtu 247 --capture-id 1 --unix-ms 1765612800000 --sensor "$sensor" \
    --device-id "$SIMULATED_DEVICE_ID" --out "$OUT_DIR/$name.log" >/dev/null
  echo "wrote $OUT_DIR/$name.log"
done <<'THROWS'
demo-capture 7 21 lsm9ds1_16g
demo-capture-2 3 17.5 lsm9ds1_16g
demo-capture-3 11 24 lsm9ds1_8g
demo-capture-4 5 19.5 bmi270
THROWS
