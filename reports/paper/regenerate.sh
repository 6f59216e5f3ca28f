#!/usr/bin/env bash
# Regenerates reports/paper/ from scratch: the three sweeps (resumable: rerun to continue after an
# interruption), then the figures, the table and the calibration. Run from the repository root:
#   bash reports/paper/regenerate.sh
# About 2.4 core-hours (about 48 min on 2 cores here); delete reports/paper/data/paper-*.jsonl first for a
# truly fresh run (otherwise finished points are kept).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release
damper=target/release/damper
for s in fast slow fields; do
  "$damper" sweep "designs/sweeps/paper-$s.toml" --output "reports/paper/data/paper-$s.jsonl"
done
for s in designs/sensitivity/sweep-*.toml; do
  "$damper" sweep "$s"
done
"$damper" figures reports/paper/data/paper-fast.jsonl reports/paper/data/paper-slow.jsonl \
  reports/paper/data/paper-fields.jsonl --out reports/paper --calibration reports/paper/calibration.toml \
  --machine "${MACHINE:-2-core x86_64 VM, 24 GiB}"
"$damper" convergence designs/paper.toml --velocity-amplitude "100 cm/s" --out reports/paper/convergence
