#!/usr/bin/env bash
# Regenerates every committed report from the current tree, so that each names the version,
# design hash and calibration it was made with (tests/provenance.rs checks them):
#   reports/paper/          the paper's figures, fits and calibration (reports/paper/regenerate.sh;
#                           about 48 min on 2 cores, resumable)
#   reports/machine-tool/   the sizing job of designs/examples/machine-tool.toml (about 10 min on 2 cores: 33 simulations, 612 s)
#   reports/response/       the two modes of designs/examples/{vertical,horizontal}-mode.toml on
#                           their dampers (`damper response`: 35 s and 55 s on 2 cores)
# Run from anywhere:   bash reports/regenerate-all.sh
# The commands write into the committed folders on purpose (explicit --out), so review
# `git diff reports/` before committing what changed.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
damper=target/release/damper
bash reports/paper/regenerate.sh
"$damper" design designs/examples/machine-tool.toml --out reports/machine-tool
for mode in vertical-mode horizontal-mode; do
  "$damper" response "designs/examples/$mode.toml" --out "reports/response/$mode"
done
