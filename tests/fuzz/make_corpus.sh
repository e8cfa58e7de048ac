#!/bin/sh
# Regenerates the seed corpora of tests/fuzz/corpus (committed; docs/reliability.md):
# node and codec seeds from real traffic (make_seeds), scenario seeds from the shipped
# scenarios. Usage: tests/fuzz/make_corpus.sh [BUILD_DIR]   (default build/fuzz)
set -eu
cd "$(dirname "$0")/../.."
build=${1:-build/fuzz}
"$build/tests/fuzz/make_seeds" tests/fuzz/corpus
mkdir -p tests/fuzz/corpus/scenario
for f in host_sim/scenarios/*.toml host_sim/experiments/*.toml tests/integration/*.toml; do
  cp "$f" "tests/fuzz/corpus/scenario/$(basename "$(dirname "$f")")-$(basename "$f")"
done
echo "make_corpus: $(ls tests/fuzz/corpus/node | wc -l) node, $(ls tests/fuzz/corpus/codec | wc -l) codec, $(ls tests/fuzz/corpus/scenario | wc -l) scenario seeds"
