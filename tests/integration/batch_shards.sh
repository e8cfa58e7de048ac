#!/bin/sh
# formation-batch --shard I/N: the shards' outputs concatenated in order equal the whole
# study's byte for byte, and so does the same study spread over a local Dask cluster by
# host_sim/tools/dask_sweep.py (two worker processes).
#   batch_shards.sh FORMATION_BATCH SOURCE_DIR WORK_DIR
set -u
B=$1 SRC=$2 W=$3
rm -rf "$W" && mkdir -p "$W"
fail() { echo "FAIL: $*"; exit 1; }
set -- "$SRC/host_sim/scenarios/default.toml" "$SRC/host_sim/scenarios/paper-case4-passive-k50.toml" \
  --runs 4 --max-duration 1.5
"$B" "$@" --quiet --threads 2 > "$W/whole.jsonl" || fail "the whole study"
[ "$(wc -l < "$W/whole.jsonl")" -eq 8 ] || fail "expected 8 runs"
: > "$W/shards.jsonl"
for i in 0 1 2; do
  "$B" "$@" --quiet --shard "$i/3" >> "$W/shards.jsonl" || fail "shard $i/3"
done
cmp "$W/whole.jsonl" "$W/shards.jsonl" || fail "3 shards concatenated differ from the whole study"
"$B" "$@" --quiet --shard 3/3 > /dev/null 2>&1 && fail "--shard 3/3 must be refused"
/usr/bin/python3 "$SRC/host_sim/tools/dask_sweep.py" --batch "$B" --shards 5 --workers 2 --out "$W/dask.jsonl" \
  -- "$@" || fail "dask_sweep"
cmp "$W/whole.jsonl" "$W/dask.jsonl" || fail "the Dask sweep differs from the whole study"
echo "PASS: whole study = 3 shards = 5 shards on a local Dask cluster (8 runs, byte for byte)"
