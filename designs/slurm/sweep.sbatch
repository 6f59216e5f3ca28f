#!/bin/bash
# Run a `damper sweep` as a Slurm job array, one shard per array task, then merge the shards.
#
# Submit from the repository root (the paths below are relative to it):
#
#   SWEEP=designs/sweeps/paper-fast.toml sbatch --array=1-8 designs/slurm/sweep.sbatch
#
# Each array task runs `damper sweep $SWEEP --shard K/N` with K = SLURM_ARRAY_TASK_ID and
# N = SLURM_ARRAY_TASK_COUNT, so the array must be numbered 1..N (`--array=1-N`; shards count
# from 1). Fast cooling splits the points (point index mod N), slow cooling whole frequency
# chains (chain index mod N; more shards than frequencies leave shards idle). Each shard writes
# <output>.shard-K-of-N.jsonl next to the sweep's results file and resumes it if resubmitted
# (finished points are skipped), so a task killed by its time limit loses only the points in
# flight: resubmit the same array.
#
# The first task (K = 1) submits the merge as a job that waits for the whole array
# (afterany: a failed point does not fail a task; a task that died leaves its shard
# incomplete, which the merge output's point count shows). The merge writes <output>.jsonl.
#
#SBATCH --job-name=damper-sweep
#SBATCH --cpus-per-task=4          # threads per shard (points of a shard run in parallel)
#SBATCH --mem-per-cpu=500M         # a 1000-grain point needs a few MB
#SBATCH --time=02:00:00            # per shard; see the cost notes in the sweep file
#SBATCH --output=damper-sweep-%A_%a.log

set -euo pipefail

SWEEP=${SWEEP:?set SWEEP to the sweep file, e.g. SWEEP=designs/sweeps/paper-fast.toml}
DAMPER=${DAMPER:-target/release/damper}   # build once on the login node: cargo build --release
K=${SLURM_ARRAY_TASK_ID:?submit as an array: sbatch --array=1-N}
N=${SLURM_ARRAY_TASK_COUNT:?submit as an array: sbatch --array=1-N}
# The sweep's results file (its `output`, or <sweep>.jsonl beside it), as `--list` prints it.
OUT=${OUT:-$("$DAMPER" sweep "$SWEEP" --list | tail -n 1 | sed 's/.*→ //')}

if [ "$K" = 1 ]; then
  # Shard files of this array: <stem>.shard-K-of-N.<ext>.
  SHARDS=""
  for k in $(seq 1 "$N"); do SHARDS="$SHARDS ${OUT%.*}.shard-$k-of-$N.${OUT##*.}"; done
  sbatch --dependency=afterany:"$SLURM_ARRAY_JOB_ID" --job-name=damper-sweep-merge \
    --cpus-per-task=1 --time=00:10:00 --output=damper-sweep-merge-%j.log \
    --wrap="$DAMPER sweep merge $OUT $SHARDS"
fi

# One thread per allocated CPU; the shard's points (or chains) run in parallel.
"$DAMPER" sweep "$SWEEP" --shard "$K/$N" --jobs "${SLURM_CPUS_PER_TASK:-1}"
