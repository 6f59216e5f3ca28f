#!/usr/bin/env bash
# Regenerates the pocket study (reports/pockets, README "damper regime"): the sweeps (resumable:
# finished points in reports/pockets/data/*.jsonl are kept; delete them for a fresh run, about
# 44 min of one core: 23 for the 13 first pockets and the check, 21 for the 11 stiffer twins at
# softening 10 and 30), then the fit, the held-out test, the charts and README, and the shipped
# pocket surrogate designs/calibration-pocket.toml (compiled in: rebuild afterwards). Run from
# anywhere:
#   bash reports/pockets/regenerate.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release
reports/pockets/run-sweeps.sh target/release/damper
target/release/damper pockets designs/sweeps/pocket-steel-*.toml designs/sweeps/pocket-lead-*.toml \
  --check designs/sweeps/pocket-issue.toml --out reports/pockets \
  --table designs/calibration-pocket.toml
cargo build --release
