#!/usr/bin/env bash
# Merges the shards of eval-array.sbatch into $RESULTS/merged: the tables one run over all
# inputs writes. Submitted by submit.sh with --dependency=afterok on the array, so it runs only
# when every shard finished; `cutsim merge` refuses missing or overlapping shards anyway.
#SBATCH --job-name=cutsim-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=cutsim-merge-%j.out
set -euo pipefail

CUTSIM=${CUTSIM:-cutsim}
RESULTS=${RESULTS:-results}

"$CUTSIM" merge "$RESULTS"/shard-* --out "$RESULTS/merged"
