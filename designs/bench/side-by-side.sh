#!/bin/bash
# Times two damper binaries against each other on this host, both at once, one per core
# (`taskset`), swapping cores each round: this host's speed moves between runs minutes apart
# (README "Benchmark"), and two runs side by side meet the same state.
#
#   bash designs/bench/side-by-side.sh ROUNDS SCENE STEPS BINARY_A BINARY_B
#
# Each round runs `BINARY bench --scene SCENE --steps STEPS --threads 1` with both binaries and
# prints both rates (particle-steps per second) and B/A; the last line gives the median of B/A
# over the rounds. Needs two cores.
set -euo pipefail
if [ $# -ne 5 ]; then
  echo "usage: $0 ROUNDS SCENE STEPS BINARY_A BINARY_B" >&2
  exit 2
fi
rounds=$1 scene=$2 steps=$3 a=$4 b=$5
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
rate() { grep -o '"particle_steps_per_second":[0-9.e+-]*' "$1" | head -n 1 | cut -d: -f2; }
ratios=()
for r in $(seq 1 "$rounds"); do
  core_a=$(((r + 1) % 2))
  core_b=$((r % 2))
  taskset -c "$core_a" "$a" bench --scene "$scene" --steps "$steps" --threads 1 --json >"$out/a" &
  taskset -c "$core_b" "$b" bench --scene "$scene" --steps "$steps" --threads 1 --json >"$out/b" &
  wait
  ra=$(rate "$out/a")
  rb=$(rate "$out/b")
  q=$(awk -v a="$ra" -v b="$rb" 'BEGIN { printf "%.4f", b / a }')
  ratios+=("$q")
  printf 'round %d: A %.4g  B %.4g  B/A %s\n' "$r" "$ra" "$rb" "$q"
done
printf '%s\n' "${ratios[@]}" | sort -g |
  awk '{ v[NR] = $1 } END { m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2;
        printf "median B/A over %d rounds: %.4f (range %.4f–%.4f)\n", NR, m, v[1], v[NR] }'
