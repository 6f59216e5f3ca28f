#!/bin/bash
# Checks designs/slurm/sweep.sbatch on a real Slurm (README "Slurm on one node"):
#
#   sudo bash designs/slurm/setup-single-node.sh     # once: a single-node Slurm on this machine
#   bash designs/slurm/check-array.sh                # SHARDS=3, DAMPER=target/release/damper
#
# It submits the quick sweep (designs/sweeps/quick.toml, 6 points) as a job array of SHARDS
# shards through sweep.sbatch, whose first task submits the dependent merge; waits for the array
# and the merge; runs the same sweep unsharded outside Slurm; and compares the merged file with
# the unsharded one line by line after sorting, every field but the wall time (`wall_seconds`).
# Exit 0 if they are equal and every job completed, 1 otherwise.
#
# Everything runs in a fresh scratch copy of designs/ under /tmp (no earlier results to resume,
# nothing written into the repository); it is kept, and its path printed, on failure.
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/../.." && pwd)
cd "$ROOT"
SHARDS=${SHARDS:-3}
TIMEOUT=${TIMEOUT:-900}   # seconds to wait for the array and for the merge
SWEEP=designs/sweeps/quick.toml
if [ -z "${DAMPER:-}" ]; then
  DAMPER=target/release/damper
  [ -x "$DAMPER" ] || cargo build --release
fi
DAMPER=$(readlink -f "$DAMPER")

fail() { echo "FAIL: $*" >&2; echo "scratch directory kept: $WORK" >&2; exit 1; }
for c in sbatch squeue scontrol sinfo; do
  command -v $c >/dev/null || { echo "error: no $c: run designs/slurm/setup-single-node.sh first" >&2; exit 1; }
done
sinfo -h >/dev/null || { echo "error: Slurm does not answer: run designs/slurm/setup-single-node.sh" >&2; exit 1; }

exec 3>&1 # wait_job reports here while its output is captured
WORK=$(mktemp -d /tmp/damper-slurm-check.XXXXXX)
cp -r designs "$WORK/"
rm -rf "$WORK"/designs/sweeps/*.jsonl "$WORK"/designs/sweeps/*.states
cd "$WORK"

LAST=$("$DAMPER" sweep $SWEEP --list | tail -n 1)
POINTS=$(sed -E 's/^[a-z]+ cooling, ([0-9]+) points.*/\1/' <<<"$LAST")
MERGED=$(sed 's/.*→ //' <<<"$LAST")
echo "damper:  $("$DAMPER" --version) ($DAMPER)"
echo "slurm:   $(sbatch --version), $(sinfo -h -o '%D node(s), %c CPUs, %m MB, %T' | head -n 1)"
echo "sweep:   $SWEEP, $POINTS points, $SHARDS shards; scratch $WORK"

# Terminal states of a job (all tasks of an array); waits until every one is terminal.
wait_job() { # id label
  local start=$SECONDS states
  while :; do
    states=$(scontrol show job -o "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 | sort | uniq -c |
      awk '{ printf "%s%s×%s", (NR > 1 ? ", " : ""), $1, $2 }')
    [ -n "$states" ] || fail "$2 (job $1) is unknown to Slurm"
    if ! grep -qE 'PENDING|RUNNING|CONFIGURING|COMPLETING|REQUEUED|RESIZING|SUSPENDED' <<<"$states"; then
      echo "$2 (job $1): $states after $((SECONDS - start)) s" >&3
      echo "$states"
      return
    fi
    if ((SECONDS - start > TIMEOUT)); then
      scancel "$1" || true
      fail "$2 (job $1) not done after $TIMEOUT s ($states; reason: $(squeue -h -j "$1" -o %r | sort -u | tr '\n' ' '))"
    fi
    sleep 2
  done
}

ARRAY=$(SWEEP=$SWEEP DAMPER=$DAMPER sbatch --parsable --array=1-"$SHARDS" "$ROOT/designs/slurm/sweep.sbatch" | cut -d';' -f1)
echo "submitted array job $ARRAY"
ARRAY_STATES=$(wait_job "$ARRAY" "array")
MERGE=$(grep -o 'Submitted batch job [0-9]*' "damper-sweep-${ARRAY}_1.log" | awk '{ print $4 }') ||
  fail "task 1 did not submit the merge (damper-sweep-${ARRAY}_1.log)"
echo "merge job $MERGE (submitted by task 1, afterany:$ARRAY)"
MERGE_STATES=$(wait_job "$MERGE" "merge")
echo "merge log: $(tail -n 1 "damper-sweep-merge-$MERGE.log")"
[ "$ARRAY_STATES" = "${SHARDS}×COMPLETED" ] || fail "array tasks: $ARRAY_STATES (logs: $WORK/damper-sweep-${ARRAY}_*.log)"
[ "$MERGE_STATES" = "1×COMPLETED" ] || fail "merge: $MERGE_STATES (log: $WORK/damper-sweep-merge-$MERGE.log)"
[ -s "$MERGED" ] || fail "no merged file $MERGED"

echo "unsharded: damper sweep $SWEEP --output unsharded.jsonl"
nice -n 10 "$DAMPER" sweep $SWEEP --output unsharded.jsonl --jobs "$(nproc)" >unsharded.log 2>&1 ||
  fail "the unsharded sweep failed (unsharded.log)"

# Every field but the wall time; lines sorted (the merge orders by frequency and amplitude, the
# unsharded file by completion).
physics() { sed -E 's/"wall_seconds":[^,}]*,?//' "$1" | sort; }
physics "$MERGED" >merged.physics
physics unsharded.jsonl >unsharded.physics
n_merged=$(wc -l <merged.physics)
n_unsharded=$(wc -l <unsharded.physics)
echo "merged $MERGED: $n_merged points; unsharded: $n_unsharded points; expected $POINTS"
[ "$n_merged" = "$POINTS" ] && [ "$n_unsharded" = "$POINTS" ] || fail "point counts differ"
if ! diff merged.physics unsharded.physics >physics.diff; then
  cat physics.diff >&2
  fail "the merged shards differ from the unsharded sweep"
fi

# Issue 16, for the record: where a shard goes with an explicit --output.
echo "note: damper sweep $SWEEP --shard 1/$SHARDS --output x.jsonl writes → $("$DAMPER" sweep $SWEEP --shard 1/"$SHARDS" --output x.jsonl --list | tail -n 1 | sed 's/.*→ //')"
echo "OK: the merged shards ($SHARDS array tasks + merge job on Slurm) equal the unsharded sweep in every field but wall_seconds ($POINTS points)"
rm -rf "$WORK"
