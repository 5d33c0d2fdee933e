#!/bin/bash
# How a study's Snakemake workflow scales with cores: a simulated study (PARTICIPANTS, half per
# group, SECONDS each, dwell mode: every sample an event) run by `snakemake --cores 1` and then
# `--cores 2`, each from empty results; prints both times, their ratio, and the throughput.
# Usage: bench/cluster_speedup.sh build/app/regard [PARTICIPANTS=200] [SECONDS=30] [WORK=/tmp/regard-cluster-bench]
set -euo pipefail
regard=$(realpath "$1") n=${2:-200} seconds=${3:-30} work=${4:-/tmp/regard-cluster-bench}
command -v snakemake >/dev/null || { echo "snakemake is not installed (Debian: snakemake)"; exit 1; }
rm -rf "$work" && mkdir -p "$work" && cd "$work"
export REGARD_PROGRESS=off
"$regard" synth-scene shelf.glb --bays 1 --products 8 --seed 3 >/dev/null
"$regard" simulate-study --scene shelf.glb --out study --per-group $((n / 2)) --duration "$seconds" --seed 5 >/dev/null
sed -i 's/fixations: {preset: tobii-glasses}/fixations: {method: dwell}/' study/study.yaml
for cores in 1 2; do
  "$regard" workflow "$PWD/study/study.yaml" --out "wf$cores" --results "$PWD/results$cores" --no-measure >/dev/null
  start=$(date +%s.%N)
  snakemake -s "wf$cores/Snakefile" --cores "$cores" --scheduler greedy -q >"snake$cores.log" 2>&1 || { tail -20 "snake$cores.log"; exit 1; }
  end=$(date +%s.%N)
  echo "$cores $(echo "$end - $start" | bc)" >>times
done
events=$(awk -F, 'NR == 1 {for (i = 1; i <= NF; ++i) if ($i == "fixations") c = i; next} {s += $c} END {print s}' \
  results1/tables/participants.csv)
read -r _ t1 < <(sed -n 1p times)
read -r _ t2 < <(sed -n 2p times)
echo "study       $n participants x $seconds s in dwell mode: $events events placed (every valid sample)"
printf "cores 1     %.1f s (%.0f events/s, %.0f participants/hour)\n" "$t1" "$(echo "$events / $t1" | bc -l)" "$(echo "$n * 3600 / $t1" | bc -l)"
printf "cores 2     %.1f s (%.0f events/s, %.0f participants/hour)\n" "$t2" "$(echo "$events / $t2" | bc -l)" "$(echo "$n * 3600 / $t2" | bc -l)"
printf "speed-up    %.2fx (goal >= 1.8x)\n" "$(echo "$t1 / $t2" | bc -l)"
cmp results1/tables/objects.csv results2/tables/objects.csv && echo "tables      the same with 1 and 2 cores"
