#!/usr/bin/env bash
# Submits a sharded cutsim batch to Slurm: an array of SHARDS eval tasks, then a merge job that
# starts only when all of them succeeded. Prints the two job ids.
#   SHARDS=16 INPUTS=/data/thingi10k RESULTS=/shared/run1 CUTSIM=/opt/cutsim examples/slurm/submit.sh
# The variables (CUTSIM, INPUTS, RESULTS, EXTRA) reach the jobs through sbatch's default
# --export=ALL.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
shards=${SHARDS:-4}
array=$(sbatch --parsable --array="0-$((shards - 1))" "$here/eval-array.sbatch")
merge=$(sbatch --parsable --dependency="afterok:$array" "$here/merge.sbatch")
echo "$array $merge"
