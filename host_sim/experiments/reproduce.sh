#!/bin/sh
# Regenerates every number and figure of docs/reproduction.md (and the benchmark line of
# docs/performance.md's batch section):
#   1. builds formation-batch (in $BUILD_DIR, default build/host),
#   2. regenerates the experiment scenarios (make_experiments.py),
#   3. flies all studies with formation-batch into $OUT_DIR (default $BUILD_DIR/reproduction),
#   4. writes the tables into docs/reproduction.md between its markers and the figures
#      into docs/figures/ (analyse.py).
#   5. fits the choices the paper leaves unpublished to its numbers (fit.py): a reduced sweep
#      by default, the full one with --full (docs/reproduction.md says how long each takes).
# About 3-4 minutes on 2 cores (reduced fit). Usage: host_sim/experiments/reproduce.sh [--full]
set -eu
FULL=
if [ "${1:-}" = "--full" ]; then FULL=--full; fi
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${BUILD_DIR:-$ROOT/build/host}
OUT=${OUT_DIR:-$BUILD/reproduction}
THREADS=${THREADS:-0}
PY=/usr/bin/python3
E=$ROOT/host_sim/experiments

if [ ! -f "$BUILD/build.ninja" ]; then
  cmake --preset host -B "$BUILD"
fi
cmake --build "$BUILD" --target formation-batch
B=$BUILD/host_sim/batch/formation-batch
$PY "$E/make_experiments.py"
mkdir -p "$OUT/traces"
T="--threads $THREADS --trace-dir $OUT/traces"

# Table 1: no randomness (measured rates, no sensor noise): one run per case, 10 TU.
$B "$E/table1-case1.toml" "$E/table1-case2.toml" "$E/table1-case3.toml" "$E/table1-case4.toml" \
  $T --trace-runs 0 --out "$OUT/table1.jsonl"
# Monte Carlo studies: 100 runs (seeds 1..100), up to 1000 TU, stop 10 TU after entering the band.
$B "$E/luenberger-case4.toml" --runs 100 --seed 1 --max-duration 1000 --settle 10 $T --trace-runs 0 --out "$OUT/luenberger.jsonl"
$B "$E/passive-k5-case4.toml" --runs 100 --seed 1 --max-duration 1000 --settle 10 $T --trace-runs 0 --out "$OUT/passive-k5.jsonl"
$B "$E/passive-k50-case4.toml" --runs 100 --seed 1 --max-duration 1000 --settle 10 $T --trace-runs 0 --out "$OUT/passive-k50.jsonl"
$B "$E/rate-free.toml" --runs 100 --seed 1 --max-duration 1000 --settle 10 $T --trace-runs 0 --out "$OUT/rate-free.jsonl"
# The settle rule does not change the results: the Luenberger study again, 100 TU, no early stop.
$B "$E/luenberger-case4.toml" --runs 100 --seed 1 --max-duration 100 --threads "$THREADS" --out "$OUT/luenberger-nosettle.jsonl"
# Ablations of the Luenberger analysis.
for a in obs1x obs2x obs5x nolimits; do
  $B "$E/ablation-luenberger-$a.toml" --runs 100 --seed 1 --max-duration 1000 --settle 10 $T --trace-runs 0 \
    --out "$OUT/ablation-$a.jsonl"
done
# The rate-free study's perturbation for the estimators (like-for-like tolerance).
for c in compare-luenberger-var05 compare-passive-k50-var05; do
  $B "$E/$c.toml" --runs 100 --seed 1 --max-duration 1000 --settle 10 --threads "$THREADS" --out "$OUT/$c.jsonl"
done
# Throughput on one core (docs/performance.md).
$B "$E/table1-case4.toml" --runs 20 --max-duration 100 --bench > "$OUT/bench.txt"
cat "$OUT/bench.txt"

$PY "$E/analyse.py" --results "$OUT" --doc "$ROOT/docs/reproduction.md" --figures "$ROOT/docs/figures" \
  --bench "$OUT/bench.txt"
$PY "$E/fit.py" $FULL --batch "$B" --work "$OUT/fit" --threads "$THREADS" --doc "$ROOT/docs/reproduction.md" \
  --figures "$ROOT/docs/figures"
