#!/bin/bash
# A study through Snakemake (`regard workflow`, docs/cluster.md), against `regard run` on the same
# study: the same files, byte for byte; killed mid-way (SIGKILL to Snakemake and its jobs) and
# restarted, the same again; a failed participant marked as regard run marks it; a 200-participant
# dwell-mode plan with a job per participant and stage; the Slurm profile's dry run with each
# rule's resources. Skipped (77) where snakemake is not installed.
# Usage: cluster_test.sh REGARD_BINARY WORK_DIR
set -euo pipefail
regard=$(realpath "$1") work=$2
command -v snakemake >/dev/null || { echo "skipped: snakemake is not installed (Debian: snakemake)"; exit 77; }
rm -rf "$work"
mkdir -p "$work"
cd "$work"
export REGARD_PROGRESS=off
fail() { echo "cluster test: $*"; exit 1; }
# Every file of a results folder but locks, with its hash.
hashes() { (cd "$1" && find . -type f ! -name .regard.lock | LC_ALL=C sort | xargs sha256sum); }

"$regard" synth-scene shelf.glb --bays 1 --products 8 --seed 3 >/dev/null
"$regard" simulate-study --scene shelf.glb --out study --per-group 2 --duration 8 --seed 3 >/dev/null
study=$PWD/study/study.yaml
"$regard" run "$study" --out "$PWD/whole" >/dev/null 2>&1

# 1. The workflow on two cores: every output the same as the whole run's.
"$regard" workflow "$study" --out wf --results "$PWD/snake" | tee workflow.log
grep -q "^measured    bake" workflow.log || fail "regard workflow measured no bake"
snakemake -s wf/Snakefile --cores 2 -q >snake.log 2>&1 || { cat snake.log; fail "snakemake failed"; }
diff <(hashes whole) <(hashes snake) || fail "the workflow's outputs differ from regard run's"
[ "$(hashes whole | wc -l)" -gt 100 ] || fail "too few outputs compared"

# 2. Killed mid-way (the whole process group: Snakemake and its jobs), then restarted.
"$regard" workflow "$study" --out wf2 --results "$PWD/killed" --no-measure >/dev/null
setsid snakemake -s wf2/Snakefile --cores 2 -q >killed.log 2>&1 &
leader=$!
for _ in $(seq 1 300); do
  [ -n "$(find killed/participants -name gaze.outcome.json 2>/dev/null | head -1)" ] && break
  sleep 0.05
done
kill -KILL -- -"$leader" 2>/dev/null || true
wait "$leader" 2>/dev/null || true
[ -f killed/run.json ] && fail "the kill came too late: the workflow had finished"
# A killed Snakemake leaves its lock on the folder: --unlock, then --rerun-incomplete.
snakemake -s wf2/Snakefile --unlock -q >/dev/null 2>&1
snakemake -s wf2/Snakefile --cores 2 -q --rerun-incomplete >resumed.log 2>&1 ||
  { cat resumed.log; fail "the restarted workflow failed"; }
diff <(hashes whole) <(hashes killed) || fail "the restarted workflow's outputs differ from regard run's"

# 3. A participant whose recording is broken: its jobs succeed, the summary marks it failed exactly
#    as regard run does.
cp -r study broken
head -c 300 study/novice-02/gazedata.gz > broken/novice-02/gazedata.gz
"$regard" run "$PWD/broken/study.yaml" --out "$PWD/broken-whole" >/dev/null 2>&1 && fail "regard run did not fail"
"$regard" workflow "$PWD/broken/study.yaml" --out wf3 --results "$PWD/broken-snake" --no-measure >/dev/null
snakemake -s wf3/Snakefile --cores 2 -q >broken.log 2>&1 || { cat broken.log; fail "snakemake failed"; }
grep -q '"status": "failed"' broken-snake/participants/novice-02/report.outcome.json || fail "no failure recorded"
cmp broken-whole/tables/participants.csv broken-snake/tables/participants.csv ||
  fail "the failed participant is not marked as regard run marks it"
diff <(hashes broken-whole) <(hashes broken-snake) || fail "the outputs with a failed participant differ"

# 4. 200 participants in dwell mode, planned: one job per participant and stage, and the summary.
"$regard" simulate-study --scene shelf.glb --out large --per-group 100 --duration 2 --seed 5 >/dev/null
sed -i 's/fixations: {preset: tobii-glasses}/fixations: {method: dwell}/' large/study.yaml
grep -q 'method: dwell' large/study.yaml || fail "the large study is not in dwell mode"
"$regard" workflow "$PWD/large/study.yaml" --out wf4 --results "$PWD/large-results" --no-measure >/dev/null
snakemake -s wf4/Snakefile -n --quiet >plan.log 2>&1 || { cat plan.log; fail "the plan failed"; }
for rule in events gaze bake report; do
  grep -qE "^$rule +200( |$)" plan.log || { cat plan.log; fail "the plan has not 200 $rule jobs"; }
done
grep -qE "^summary +1( |$)" plan.log || fail "the plan has no summary job"

# 5. The Slurm profile's dry run: every job with its rule's resources (no cluster needed).
snakemake -s wf/Snakefile --profile wf/slurm -n --forceall >slurm.log 2>&1 || { cat slurm.log; fail "the Slurm dry run failed"; }
bake_mem=$(awk '/^rule bake:/{b=1} b&&/mem_mb=/{sub(/.*mem_mb=/,""); sub(/,.*/,""); print; exit}' wf/Snakefile)
[ -n "$bake_mem" ] || fail "the bake rule has no mem_mb"
grep -q "mem_mb=$bake_mem" slurm.log || { cat slurm.log; fail "the dry run does not show the bake's memory"; }
if command -v sbatch >/dev/null; then echo "sbatch found: a real cluster run is possible"; else
  echo "no Slurm here (sbatch not found): the profile was checked by its dry run"; fi
echo "cluster test: the workflow gives regard run's outputs, resumes after a kill, marks failures, plans 200 participants"
