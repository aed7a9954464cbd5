#!/usr/bin/env bash
# One shard of a cutsim batch per array task. Submit with submit.sh, or by hand:
#   sbatch --array=0-3 eval-array.sbatch
# Each task evaluates the inputs whose path hashes to its shard and writes $RESULTS/shard-<i>;
# a task that is restarted (requeued, preempted) resumes where it stopped.
#SBATCH --job-name=cutsim-eval
#SBATCH --array=0-3
#SBATCH --cpus-per-task=1
#SBATCH --output=cutsim-eval-%A_%a.out
set -euo pipefail

CUTSIM=${CUTSIM:-cutsim}      # the cutsim binary
INPUTS=${INPUTS:-objects}     # files or folders of meshes, paths as every task sees them
RESULTS=${RESULTS:-results}   # a shared folder: one shard-<i> folder per task
EXTRA=${EXTRA:-}              # more eval flags, the same for every task (e.g. --no-robot)

shard="$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT"
out="$RESULTS/shard-$SLURM_ARRAY_TASK_ID"
# --allow-failures: objects that failed are rows that say why, and the shard is done (the merge
# and the gate judge them). Anything else (bad usage, a write error, a killed run) fails the task.
# shellcheck disable=SC2086 # INPUTS and EXTRA are lists of words
"$CUTSIM" eval $INPUTS $EXTRA --shard "$shard" --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume --quiet \
    --allow-failures --out "$out"
