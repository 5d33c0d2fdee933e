#!/usr/bin/env bash
# The web viewer's browser test: a small simulated study (two experts, two novices on a one-bay
# shelf), regard run on it, then viewer/test/browser_test.mjs on its pages in headless Chromium.
# Usage: browser_test.sh PATH/TO/regard BUILD/viewer WORK_DIR   (exit 77: no Chromium, skipped)
# The report pages are compared with the pictures in viewer/test/references/ (REGARD_UPDATE_REFERENCES=1
# writes them anew: look at them before committing).
set -euo pipefail
regard=$1 viewer=$2 work=$3
chromium=${REGARD_CHROMIUM:-/usr/bin/chromium}
if [ ! -x "$chromium" ]; then
  echo "skipped: no Chromium at $chromium (./dev test installs it)"
  exit 77
fi
rm -rf "$work"
mkdir -p "$work"
"$regard" synth-scene "$work/shelf.glb" --bays 1 --products 20 --seed 3 --label-resolution 64 > /dev/null
"$regard" simulate-study --scene "$work/shelf.glb" --out "$work/study" --per-group 2 --duration 15 --seed 3 \
  > /dev/null
"$regard" run "$work/study/study.yaml" --out "$work/results" > /dev/null
cd "$viewer"
REGARD_REFERENCES=${REGARD_REFERENCES:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/viewer/test/references} \
  node test/browser_test.mjs "$work/results" "$work/viewer.png"
