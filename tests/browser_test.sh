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
# With the shared data: a 360° video study too (one HTC Vive Pro Eye trial on a 10 m sphere).
vive=${REGARD_DATA_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/shared/data}/eyedentify3d/HTC_Vive_Pro
inside=""
if [ -f "$vive/TESTNA01_360VR_Fist3.csv" ]; then
  mkdir -p "$work/vive360"
  "$regard" synth-scene "$work/vive360/sphere.glb" --video-sphere 10 --centre 1.0 1.2 -0.5 > /dev/null
  cat > "$work/vive360/study.yaml" <<EOF
study: vive360
scene: {file: sphere.glb, targets: [video]}
participants:
  - {id: TESTNA01-360VR, recording: $vive/TESTNA01_360VR_Fist3.csv}
pipeline: {fixations: {preset: vr-idt}, textures: {resolution: 256}}
outputs: {renders: false}
EOF
  "$regard" run "$work/vive360/study.yaml" --out "$work/vive360/results" > /dev/null 2>&1
  inside="$work/vive360/results"
fi
cd "$viewer"
REGARD_REFERENCES=${REGARD_REFERENCES:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/viewer/test/references} \
  node test/browser_test.mjs "$work/results" "$work/viewer.png" $inside
