#!/usr/bin/env bash
# The bundled example: what regard's pipeline can do today, on data it makes itself.
#  1. simulate a Tobii Pro Glasses 3 recording with planted fixations, blinks and noise;
#  2. read it back as any Tobii file and print its data-quality summary, to compare with the truth;
#  3. the same summary as JSON for scripts;
#  4. fixations, saccades and blinks with Tobii's I-VT filter, as events.tsv (compare with the
#     number of planted fixations printed by step 1);
#  5. the scene check of examples/room.gltf (a room with three posters and a shelf as targets);
#  6. each fixation's 3D point of regard in that room, the head taken as fixed at the room's origin,
#     by ray casting with the vergence depth choosing among the surfaces (hybrid);
#  7. Attention Textures of the posters and the shelf (raw EXR and viridis PNG per target);
#  8. a procedural supermarket shelf behind a fence with simulated looks at its products, and
#  9. its products' Attention Textures with shadow-map visibility (one eye may see past a bar), and
#     pictures of the heat-mapped shelf (regard render; OpenGL on headless EGL);
# 10. the bundled study (examples/supermarket): a shelf, twelve simulated shoppers in two groups
#     that prefer different products (Tobii Glasses 3 recordings with head poses), and
# 11. regard run on its study file: per-participant reports, subgroup heat maps on one scale, the
#     comparison with its permutation test, and tidy tables for R or pandas;
# 12. where the shared data is present ($REGARD_DATA_DIR, default ../shared/data): the real HTC Vive
#     Pro Eye trials of EyeDentify3D (one in a 360° video, two with a 2D video) as a study on the
#     sphere the video is shown on.
# Usage: examples/demo.sh PATH/TO/regard [OUT_DIR]
set -euo pipefail
regard=${1:?usage: demo.sh PATH/TO/regard [OUT_DIR]}
out=${2:-out/demo}
mkdir -p "$out"
echo "== regard simulate: a 30 s Tobii Glasses 3 recording at 100 Hz, noise 0.05 deg per axis"
"$regard" simulate "$out/gazedata.gz" --format tobii-g3 --duration 30 --rate 100 --noise 0.05 --seed 1
echo
echo "== regard inspect $out/gazedata.gz"
"$regard" inspect "$out/gazedata.gz"
"$regard" inspect "$out/gazedata.gz" --json > "$out/quality.json"
echo
echo "== regard events: fixations with Tobii's I-VT filter"
"$regard" events "$out/gazedata.gz" --preset tobii-ivt --out "$out/events.tsv"
head -4 "$out/events.tsv" | cut -f1-5
echo
here=$(cd "$(dirname "$0")" && pwd)
echo "== regard scene: the room the viewer stands in"
"$regard" scene "$here/room.gltf" --targets 'Poster.*' --targets Shelf --uv-images "$out/uv"
echo
echo "== regard gaze: where in the room each fixation landed"
"$regard" gaze "$out/events.tsv" --scene "$here/room.gltf" --targets 'Poster.*' --targets Shelf --head-fixed \
  --method hybrid --out "$out/por.tsv"
echo
echo "== regard bake: Attention Textures of the targets"
"$regard" bake --scene "$here/room.gltf" --events "$out/por.tsv" --targets 'Poster.*' --targets Shelf \
  --resolution 256 --out "$out/attention"
echo
echo "== regard synth-scene: a supermarket shelf behind a fence, and 1,000 simulated looks at its products"
"$regard" synth-scene "$out/shelf.glb" --bays 2 --products 40 --triangles 100000 --occluder fence \
  --looks 1000 --looks-out "$out/shelf_looks.tsv"
echo
echo "== regard bake: the products' Attention Textures, through the fence, with shadow maps"
"$regard" bake --scene "$out/shelf.glb" --events "$out/shelf_looks.tsv" --targets 'product_*' \
  --visibility shadowmap --resolution 0 --out "$out/shelf_attention"
echo
echo "== regard render: pictures of the heat-mapped shelf, from cameras chosen from the attention"
"$regard" render --scene "$out/shelf.glb" --attention "$out/shelf_attention" --targets 'product_*' \
  --out "$out/shelf_renders" || echo "(no pictures here: regard render needs OpenGL; the demo goes on)"
echo
echo
echo "== the bundled study (examples/supermarket): a shelf and twelve simulated shoppers in two groups"
"$regard" synth-scene "$out/supermarket/shelf.glb" --bays 2 --products 40 --seed 7
"$regard" simulate-study --scene "$out/supermarket/shelf.glb" --out "$out/supermarket/study" --per-group 6 \
  --duration 30 --seed 7
echo
echo "== regard run: every participant, then the subgroups, their comparison, tables and reports"
"$regard" run "$out/supermarket/study/study.yaml" --out "$out/supermarket/results"
echo
data=${REGARD_DATA_DIR:-$here/../../shared/data}
vive="$data/eyedentify3d/HTC_Vive_Pro"
if [ -f "$vive/TESTNA01_360VR_Fist3.csv" ]; then
  vive=$(cd "$vive" && pwd)
  echo "== real data: HTC Vive Pro Eye trials in a 360° video and with a 2D video, on the video's sphere"
  "$regard" synth-scene "$out/vive360/sphere.glb" --video-sphere 10 --centre 1.0 1.2 -0.5
  cat > "$out/vive360/study.yaml" <<EOF
# The EyeDentify3D HTC Vive Pro Eye trials (SRanipal logs with head poses), gaze on a 10 m sphere.
study: vive360
scene: {file: sphere.glb, targets: [video]}
participants:
  - id: TESTNA01-360VR
    attributes: {subject: TESTNA01, condition: 360VR}
    recording: $vive/TESTNA01_360VR_Fist3.csv
  - id: TESTNA01-2D
    attributes: {subject: TESTNA01, condition: 2D}
    recording: $vive/TESTNA01_2D_Fist3.csv
  - id: TESTNA05-2D
    attributes: {subject: TESTNA05, condition: 2D}
    recording: $vive/TESTNA05_2D_Spread7.csv
pipeline:
  fixations: {preset: vr-idt}
  textures: {resolution: 1024}
subgroups:
  video360: condition == "360VR"
  video2d: condition == "2D"
comparisons:
  - [video360, video2d]
EOF
  "$regard" run "$out/vive360/study.yaml" --out "$out/vive360/results"
else
  echo "(the real-data study is left out: no $vive/TESTNA01_360VR_Fist3.csv; set REGARD_DATA_DIR)"
fi
echo
echo "wrote $out/gazedata.gz, $out/quality.json, $out/events.tsv, $out/events.json, $out/uv/, $out/por.tsv, $out/attention/, $out/shelf.glb, $out/shelf_attention/, $out/shelf_renders/, the study's results in $out/supermarket/results/ (open index.html) and, with the shared data, $out/vive360/results/"
