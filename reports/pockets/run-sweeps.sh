#!/usr/bin/env bash
# Runs the pocket study's sweeps (designs/sweeps/pocket-*.toml) one after the other with one job
# each; a sweep resumes when rerun on its output. Usage: reports/pockets/run-sweeps.sh [DAMPER]
# [SWEEP...] (default: target/release/damper, every pocket sweep).
set -euo pipefail
cd "$(dirname "$0")/../.."
damper=${1:-target/release/damper}
shift || true
sweeps=("$@")
[ ${#sweeps[@]} -gt 0 ] || sweeps=(designs/sweeps/pocket-*.toml)
for s in "${sweeps[@]}"; do
    nice -n 10 "$damper" sweep "$s" --jobs 1 >/dev/null
done
