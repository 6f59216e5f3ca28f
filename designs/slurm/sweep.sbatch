#!/bin/bash
# Run a `damper sweep` as a Slurm job array, one shard per array task, then merge the shards.
#
# Submit from the repository root (the paths below are relative to it):
#
#   SWEEP=designs/sweeps/paper-fast.toml sbatch --array=1-8 designs/slurm/sweep.sbatch
#   SWEEP=designs/sweeps/paper-fast.toml sbatch --array=1-8 --cpus-per-task=4 designs/slurm/sweep.sbatch
#
# Each array task runs `damper sweep $SWEEP --shard K/N` with K = SLURM_ARRAY_TASK_ID and
# N = SLURM_ARRAY_TASK_COUNT, so the array must be numbered 1..N (`--array=1-N`; shards count
# from 1). Fast cooling splits the points (point index mod N), slow cooling whole frequency
# chains (chain index mod N; more shards than frequencies leave shards idle). Each shard writes
# its own results file next to the sweep's (the name `damper sweep --shard K/N --list` prints,
# <stem>.shard-K-of-N.jsonl) and resumes it if resubmitted (finished points are skipped), so a
# task killed by its time limit loses only the points in flight: resubmit the same array.
#
# The first task (K = 1) submits the merge as a job that waits for the whole array
# (afterany: a failed point does not fail a task; a task that died leaves its shard
# incomplete, which the merge output's point count shows). The merge writes the sweep's results
# file (its `output`, or <sweep>.jsonl beside it), or $OUT if set. The merge's job id is printed
# in the log of task 1 ("Submitted batch job <id>").
#
# One CPU per task by default, which fits any node (a request larger than every node pends for
# ever with Reason=PartitionConfig). With --cpus-per-task=C the points of a shard run C at a time.
# Checked on a real single-node Slurm 22.05: designs/slurm/check-array.sh.
#
#SBATCH --job-name=damper-sweep
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu=500M         # a 1000-grain point needs a few MB
#SBATCH --time=02:00:00            # per shard; see the cost notes in the sweep file
#SBATCH --output=damper-sweep-%A_%a.log

set -euo pipefail

SWEEP=${SWEEP:?set SWEEP to the sweep file, e.g. SWEEP=designs/sweeps/paper-fast.toml}
DAMPER=${DAMPER:-target/release/damper}   # build once on the login node: cargo build --release
K=${SLURM_ARRAY_TASK_ID:?submit as an array: sbatch --array=1-N}
N=${SLURM_ARRAY_TASK_COUNT:?submit as an array: sbatch --array=1-N}

# The results file a `damper sweep … --list` would write (its last line ends in "→ <file>").
target() { "$DAMPER" sweep "$SWEEP" "$@" --list | tail -n 1 | sed 's/.*→ //'; }

if [ "$K" = 1 ]; then
  OUT=${OUT:-$(target)}
  # The shard files as the binary names them (no --output: with --output X every shard would
  # write into X itself).
  SHARDS=""
  for k in $(seq 1 "$N"); do SHARDS="$SHARDS $(target --shard "$k/$N")"; done
  sbatch --dependency=afterany:"$SLURM_ARRAY_JOB_ID" --job-name=damper-sweep-merge \
    --cpus-per-task=1 --mem-per-cpu=500M --time=00:10:00 --output=damper-sweep-merge-%j.log \
    --wrap="$DAMPER sweep merge $OUT $SHARDS"
fi

# One thread per allocated CPU; the shard's points (or chains) run in parallel.
"$DAMPER" sweep "$SWEEP" --shard "$K/$N" --jobs "${SLURM_CPUS_PER_TASK:-1}"
