#!/bin/bash
# Runs the shell blocks of docs/your-own-study.md, in order, in an empty folder, with regard on the
# PATH, then checks what the page says they make. Skipped (77) where the shared data is absent.
# Usage: walkthrough_test.sh REGARD_BINARY DOC WORK_DIR DATA_DIR
set -euo pipefail
regard_bin=$(realpath "$1") doc=$(realpath "$2") work=$3
data=${REGARD_DATA_DIR:-$4}
if [ ! -f "$data/eyelink/mono500.asc.gz" ]; then
  echo "skipped: the walkthrough's recordings are not in $data/eyelink"
  exit 77
fi
rm -rf "$work"
mkdir -p "$work"
awk '/^```sh$/ {on = 1; next} /^```$/ {on = 0; next} on {print}' "$doc" > "$work/walkthrough.sh"
[ -s "$work/walkthrough.sh" ] || { echo "no sh blocks in $doc"; exit 1; }
cd "$work"
PATH="$(dirname "$regard_bin"):$PATH" REGARD_DATA_DIR="$data" REGARD_PROGRESS=off \
  bash -euo pipefail walkthrough.sh
fail() { echo "walkthrough: $*"; exit 1; }
# Four trials each from the messages, then from the table with their conditions.
[ "$(wc -l < results/tables/trials.csv)" -eq 9 ] || fail "trials.csv: expected 8 trials"
grep -q '^mono,1,far,2.527,3.507,' results/tables/trials.csv || fail "trials.csv: mono's trial 1 is not far"
grep -q '^bino,3,far,' results/tables/trials.csv || fail "trials.csv: bino's trial 3 is not far"
[ "$(grep -c '^mono,[0-3],\(near\|far\),video,dwell_s,' results/tables/objects.csv)" -eq 4 ] ||
  fail "objects.csv: expected a dwell row per trial of mono's"
grep -q '^near-vs-far,near,far,scene,p_js,' results/tables/similarity.csv || fail "similarity.csv: no within comparison"
[ -d results/participants/bino/attention/conditions/near ] || fail "no per-condition textures"
grep -q '"failed": 0' run-summary.json || fail "run-summary.json: a participant failed"
echo "walkthrough: every step ran"
