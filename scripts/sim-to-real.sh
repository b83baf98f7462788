#!/usr/bin/env bash
# Synthetic against real (docs/results.md): the Milford corridor pair of tests/data/corridor mined,
# the demo recipe generated with --match against it, both evaluated with the shipped suite, then
# `transfer` and `report` comparing them and the report page checked in headless Chromium.
# Usage: scripts/sim-to-real.sh [OUT]   (default out/sim-to-real; DOCS=1 also copies the figure and
# the page's screenshot into docs/images/). Rerun it after the worlds change: docs/results.md quotes it.
set -euo pipefail
OUT=${1:-out/sim-to-real}
BIN=${BIN:-.venv/bin}
JOBS=${JOBS:-2}
mkdir -p "$OUT"

# The corridor in TUM's layout: frames 0.2 s apart, laid 1 m apart along x (its README's approximation).
for name in ref query; do
  tum="$OUT/tum/corridor-$name"
  rm -rf "$tum" && mkdir -p "$tum/rgb"
  echo "# timestamp filename" > "$tum/rgb.txt"
  echo "# timestamp tx ty tz qx qy qz qw" > "$tum/groundtruth.txt"
  i=0
  for img in tests/data/corridor/$name/*.jpg; do
    t=$(awk -v i="$i" 'BEGIN { printf "%.6f", 0.2 * i }')
    cp "$img" "$tum/rgb/$t.jpg"
    echo "$t rgb/$t.jpg" >> "$tum/rgb.txt"
    echo "$t $i.000 0 0 0 0 0 1" >> "$tum/groundtruth.txt"
    i=$((i + 1))
  done
  "$BIN/topobench" import tum "$tum" --out "$OUT/corridor-$name" --force
done

"$BIN/topobench" mine "$OUT/corridor-ref" "$OUT/corridor-query" --out "$OUT/corridor" --force --quiet
"$BIN/topobench" generate demo --match "$OUT/corridor" --out "$OUT/demo-matched" --jobs "$JOBS" --force --quiet
"$BIN/topobench" evaluate "$OUT/corridor" --suite topobench --out "$OUT/corridor-run" --jobs "$JOBS" --force --quiet
"$BIN/topobench" evaluate "$OUT/demo-matched" --suite topobench --out "$OUT/demo-run" --jobs "$JOBS" --force --quiet
"$BIN/topobench" transfer "$OUT/demo-run" "$OUT/corridor-run" --out "$OUT/transfer" --force --quiet
"$BIN/topobench" report "$OUT/demo-run" "$OUT/corridor-run" --out "$OUT/report" --force > /dev/null
"$BIN/python" scripts/check-report-page.py "$OUT/report/index.html" "$OUT/report-page.png"
if [ "${DOCS:-0}" = 1 ]; then
  cp "$OUT/transfer/transfer.png" docs/images/transfer-corridor.png
  cp "$OUT/report-page.png" docs/images/report-page.png
  cp "$OUT/demo-matched/generation/match.png" docs/images/match-corridor.png
fi
