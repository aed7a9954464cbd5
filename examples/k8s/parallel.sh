#!/usr/bin/env bash
# The same sharded batch on one or a few machines with GNU parallel: N shards at a time (add
# `-S host1,host2 --wd .` to spread them over machines that share this folder), then the merge.
set -euo pipefail
N=${N:-4}
parallel -j "$N" cutsim eval "${INPUTS:-objects}" --shard {}/"$N" --jobs 1 --resume --quiet --out results/shard-{} ::: $(seq 0 $((N - 1))) || true
cutsim merge results/shard-* --out results/merged   # refuses a shard that did not finish
