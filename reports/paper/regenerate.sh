#!/usr/bin/env bash
# Regenerates reports/paper/ from scratch: the three sweeps (resumable: rerun to continue after an
# interruption), then the figures, the table and the calibration. Run from the repository root:
#   bash reports/paper/regenerate.sh
# About 2 core-hours (the README's "Cost" section has the measured time and particle-steps);
# delete reports/paper/data/paper-*.jsonl and twin-*.jsonl first for a truly fresh run
# (otherwise finished points are kept).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release
damper=target/release/damper
for s in paper-fast paper-slow paper-fields twin-fast twin-slow; do
  "$damper" sweep "designs/sweeps/$s.toml" --output "reports/paper/data/$s.jsonl"
done
# The candidate scenes (a reduced grid each) and the glass study (seeds 1-4 at 5 Hz); their
# sweep files name their outputs in reports/paper/data/.
candidates=(candidate-disks-240-r2 candidate-disks-400-r37-lid3m candidate-disks-70-r37 candidate-spheres-1000-r1)
glass=(glass-fast glass-slow-seed1 glass-slow-seed2 glass-slow-seed3 glass-slow-seed4)
for s in "${candidates[@]}" "${glass[@]}"; do
  "$damper" sweep "designs/sweeps/$s.toml"
done
# The sensitivity sweeps of the sphere scene (designs/paper-spheres.toml) are not rerun here:
#   for s in designs/sensitivity/sweep-*.toml; do "$damper" sweep "$s"; done
# Snapshots of the bed at Fig. 1's points (20 Hz; 1900 and 1250 cm/s fail with these soft grains):
# the field sweep's design and seed at the same f and Aω, so the same runs as its lines when both
# are made by the same version (b in the .json beside each; about 10–45 s each). A point whose run
# stops gets no snapshot (its error is in the .json's place). The README shows them beside Fig. 1
# (`damper figures` finds reports/paper/snapshots/*/snapshots.png).
mkdir -p reports/paper/snapshots
for v in 600 100 15; do
  "$damper" simulate designs/paper.toml --frequency "20 Hz" --velocity-amplitude "$v cm/s" \
    --snapshots "reports/paper/snapshots/20hz-${v}cms" --json \
    > "reports/paper/snapshots/20hz-${v}cms.json" 2> "reports/paper/snapshots/20hz-${v}cms.log" \
    || echo "no snapshot at 20 Hz, $v cm/s: see reports/paper/snapshots/20hz-${v}cms.log"
done
"$damper" figures reports/paper/data/paper-fast.jsonl reports/paper/data/paper-slow.jsonl \
  reports/paper/data/paper-fields.jsonl --twin reports/paper/data/twin-fast.jsonl \
  reports/paper/data/twin-slow.jsonl \
  --candidates $(printf 'reports/paper/data/%s.jsonl ' "${candidates[@]}") \
  --glass $(printf 'reports/paper/data/%s.jsonl ' "${glass[@]}") \
  --out reports/paper --calibration reports/paper/calibration.toml \
  --machine "${MACHINE:-2-core x86_64 VM, 24 GiB}"
"$damper" convergence designs/paper.toml --velocity-amplitude "100 cm/s" --out reports/paper/convergence
