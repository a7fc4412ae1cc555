#!/usr/bin/env bash
# The simulated device's capture (public/sim/demo-capture.log), written by the firmware's device
# simulator from a seeded simulated throw, so the demo runs the real device core's bytes.
# Run from anywhere after `make firmware` (or cmake --build build/firmware --target moladis-devsim).
# The e2e runner regenerates it and checks the committed file is byte-identical.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
OUT="${1:-$ROOT/web/public/sim/demo-capture.log}"
DEVSIM="${MOLADIS_DEVSIM:-$ROOT/build/firmware/moladis-devsim}"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
"$ROOT/.venv/bin/moladis" simulate --seed 7 --release-speed-mps 21 --out "$TMP/capture.csv" --truth "$TMP/truth.csv" >/dev/null
"$DEVSIM" "$TMP/capture.csv" --mtu 247 --capture-id 1 --unix-ms 1765612800000 --out "$OUT" >/dev/null
echo "wrote $OUT"
