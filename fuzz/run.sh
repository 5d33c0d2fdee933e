#!/usr/bin/env bash
# Runs every fuzz target for SECONDS each: fuzz/run.sh BUILD_DIR SECONDS DATA_DIR
# Each target starts from the corpus kept in the repository (fuzz/corpus/<target>), what earlier
# local runs found (BUILD_DIR/corpus/<target>, written to), and seeds taken from the shared data
# (the heads of real files, made into BUILD_DIR/seeds/<target>). Memory is capped per input
# (-rss_limit_mb, -malloc_limit_mb): an allocation driven by a declared size is a finding. A crash,
# leak, timeout or memory finding stops the run with the input saved in BUILD_DIR/findings/; add it
# to fuzz/corpus/<target> and a regression test once fixed.
# REGARD_FUZZ_RUNS=N (CI) runs N inputs a target from seed 1 instead, without the local corpus: a
# bounded run that takes nearly the same path on every machine with the same data (libFuzzer's
# mutations depend on the seed; which inputs it keeps can still differ a little with timing).
set -euo pipefail
build=${1:?usage: run.sh BUILD_DIR SECONDS DATA_DIR}
seconds=${2:-60}
data=${3:-../shared/data}
here=$(cd "$(dirname "$0")" && pwd)

seed() {  # seed TARGET FILE...: the first 64 KiB of each file (decompressed if gzip)
  local target=$1
  shift
  mkdir -p "$build/seeds/$target"
  local f n=0
  for f in "$@"; do
    [ -f "$f" ] || continue
    n=$((n + 1))
    if gzip -t "$f" 2>/dev/null; then
      (zcat "$f" 2>/dev/null || true) | head -c 65536 >"$build/seeds/$target/$n" || true
    else
      head -c 65536 "$f" >"$build/seeds/$target/$n"
    fi
  done
}

if [ -d "$data" ]; then
  seed recording_fuzz "$data"/pupil-core-tutorials/tutorial10_export/gaze_positions.csv \
    "$data"/eyedentify3d/Pupil_Invisible/trampoline_01/gaze.csv \
    "$data"/eyedentify3d/Tobii_Pro_Glasses_3/calibration_1/gazedata.gz \
    "$data"/eyedentify3d/HTC_Vive_Pro/TESTNA05_2D_Spread7.csv \
    "$data"/eyedentify3d/Pico_Neo_3_Pro/boxing_VR.csv \
    "$data"/tobii-glasses2-glassesviewer-demo/demo_data/projects/raoscyb/recordings/gzz7stc/segments/1/livedata.json.gz \
    $(find "$data/eyelink" -name '*.asc*' 2>/dev/null | head -3) \
    $(find "$data/andersson2017" -name '*.tsv' 2>/dev/null | head -2)
  # The recording target reads its first byte as the format: prefix each seed with 0 (detect).
  for f in "$build"/seeds/recording_fuzz/*; do
    [ -f "$f" ] && { printf '\0' | cat - "$f" >"$f.x" && mv "$f.x" "$f"; }
  done
  seed gltf_fuzz $(find "$data/gltf-assimp-testmodels/glTF2" \( -name '*.gltf' -o -name '*.glb' \) -size -64k 2>/dev/null | head -60)
fi

mkdir -p "$build/findings"
status=0
for target in recording_fuzz gltf_fuzz study_fuzz events_tsv_fuzz marker_map_fuzz scene_camera_fuzz; do
  mkdir -p "$build/corpus/$target" "$build/seeds/$target"
  if [ -n "${REGARD_FUZZ_RUNS:-}" ]; then
    echo "== $target: $REGARD_FUZZ_RUNS inputs from seed 1"
    budget=(-runs="$REGARD_FUZZ_RUNS" -seed=1)
    rm -rf "$build/ci-corpus/$target" && mkdir -p "$build/ci-corpus/$target"
    first="$build/ci-corpus/$target"
  else
    echo "== $target: ${seconds} s"
    budget=(-max_total_time="$seconds")
    first="$build/corpus/$target"
  fi
  if ! "$build/fuzz/$target" "${budget[@]}" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=20 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$build/findings/$target-" \
    "$first" "$here/corpus/$target" "$build/seeds/$target" 2>"$build/$target.log"; then
    tail -40 "$build/$target.log"
    status=1
  else
    grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb)|^#[0-9]+ *DONE" "$build/$target.log" || true
    grep -E "cov: [0-9]+" "$build/$target.log" | tail -1 || true
  fi
done
exit $status
