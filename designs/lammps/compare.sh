#!/bin/bash
# Throughput of damper against LAMMPS on the same machine, in one run (README "Throughput against
# LAMMPS"). Both run one process with one thread; particle-steps per second are grains × timed
# steps / wall time of the timed steps (LAMMPS: N × steps / "Loop time" of its last run).
#
#   bash designs/lammps/compare.sh                 # 2D dense-100 and the 3D shaken box
#   ONLY=2d REPEAT=5 bash designs/lammps/compare.sh
#
# Scenes: 2D `damper bench --scene dense-100` against designs/lammps/dense2d.in (1000 grains);
# 3D `damper bench --scene $SCENE3D` against designs/lammps/shaken3d.in (10^4 spheres), if the
# damper binary knows that scene (otherwise it says so and times LAMMPS alone).
#
# Environment:
#   DAMPER    the damper binary (default: target/release/damper, built if missing)
#   LMP       the LAMMPS binary (default: lmp; installed with apt-get if missing)
#   REPEAT    repetitions of the 2D pair, damper and LAMMPS alternating; medians reported (3)
#   REPEAT3D  repetitions of the 3D pair (1)
#   STEPS2D   timed steps in 2D (5000), STEPS3D timed steps in 3D (1000)
#   WARMUP3D  driving cycles before timing in 3D, both programs (4)
#   SCENE3D   the 3D damper bench scene (shaken3d)
#   ONLY      2d or 3d to run one of them
# The machine's load (uptime) is printed before and after, and LAMMPS's own "CPU use" of each
# timed run: below ~95 % another process took the core and the numbers are low.
set -euo pipefail

cd "$(dirname "$0")/../.."
HERE=designs/lammps
REPEAT=${REPEAT:-3}
REPEAT3D=${REPEAT3D:-1}
STEPS2D=${STEPS2D:-5000}
STEPS3D=${STEPS3D:-1000}
WARMUP3D=${WARMUP3D:-4}
SCENE3D=${SCENE3D:-shaken3d}
ONLY=${ONLY:-}
LMP=${LMP:-lmp}
CORES=$(nproc --all)
export OMP_NUM_THREADS=1 RAYON_NUM_THREADS=1

if ! command -v "$LMP" >/dev/null; then
  echo "LAMMPS ($LMP) not found: installing Debian's lammps package" >&2
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq lammps >/dev/null
  LMP=lmp
fi
if ! "$LMP" -h 2>/dev/null | grep "gran/hertz/history" >/dev/null; then
  echo "error: $LMP has no gran/hertz/history (the GRANULAR package)" >&2
  exit 1
fi
if [ -z "${DAMPER:-}" ]; then
  DAMPER=target/release/damper
  [ -x "$DAMPER" ] || cargo build --release
fi
# A thread count option, once bench has one.
THREADS=()
if "$DAMPER" bench --help | grep -- "--threads" >/dev/null; then THREADS=(--threads 1); fi

WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

# One damper bench run; prints "particle_steps_per_second contacts_per_grain rebuilds_per_100".
damper_run() { # scene steps [bench options…]
  local scene=$1 steps=$2
  shift 2
  "$DAMPER" bench --scene "$scene" --steps "$steps" --json "${THREADS[@]}" "$@" 2>/dev/null |
    grep "\"scene\":\"$scene\"" |
    sed -E 's/.*"particle_steps_per_second":([^,]*),"contacts_per_grain":([^,]*),"rebuilds_per_100_steps":([^,]*),.*/\1 \2 \3/' |
    awk '{ printf "%.4e %.3f %.1f\n", $1, $2, $3 }'
}

# One LAMMPS run; prints "particle_steps_per_second contacts_per_grain rebuilds_per_100 cpu%".
lammps_run() { # input steps [-var name value…]
  local input=$1 steps=$2
  shift 2
  (cd "$WORK" && "$LMP" -in "$OLDPWD/$input" -var steps "$steps" "$@" \
    -log log.lammps -echo none -screen none)
  awk -v steps="$steps" '
    /^Loop time of/ { wall = $4; n = $(NF - 1); s = $(NF - 4); cpg = last[3] }
    /CPU use with/  { cpu = $1 }
    /^Neighbor list builds/ { builds = $NF }
    $1 ~ /^[0-9]+$/ && NF >= 3 { split($0, last) }
    END { printf "%.4e %.3f %.1f %s\n", n * s / wall, cpg, 100 * builds / s, cpu }
  ' "$WORK/log.lammps"
}

median() { sort -g | awk '{ v[NR] = $1 } END { printf "%.3e\n", (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }'; }
best() { sort -g | tail -n 1 | awk '{ printf "%.3e\n", $1 }'; }

echo "machine: $CORES cores, $(uptime | sed 's/.*load/load/')"
echo "damper:  $("$DAMPER" --version)  ($DAMPER)"
echo "LAMMPS:  $("$LMP" -h | sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' | head -n 1) ($(command -v "$LMP")), 1 process, OMP_NUM_THREADS=1"
echo

# Runs one scene pair REPEAT times, damper and LAMMPS alternating, and appends a table row:
# scene|N|steps|damper median|LAMMPS median|damper best|LAMMPS best|contacts|rebuilds.
ROWS=()
compare() { # label grains damper-scene lammps-input steps repeat warmup-option lammps-vars…
  local label=$1 grains=$2 scene=$3 input=$4 steps=$5 repeat=$6 warm=$7
  shift 7
  local d="$WORK/$label.damper" l="$WORK/$label.lammps" have=1
  : >"$d"
  : >"$l"
  # Does the binary know the scene? (one step, no warm-up: cheap)
  if [ -z "$(damper_run "$scene" 1 --warmup 0 || true)" ]; then have=""; fi
  for r in $(seq 1 "$repeat"); do
    if [ -n "$have" ]; then damper_run "$scene" "$steps" $warm >>"$d"; fi
    lammps_run "$input" "$steps" "$@" >>"$l"
    echo "$label run $r/$repeat: damper $([ -n "$have" ] && tail -n 1 "$d" | cut -d' ' -f1 || echo -)," \
      "LAMMPS $(tail -n 1 "$l" | cut -d' ' -f1) particle-steps/s (LAMMPS CPU use $(tail -n 1 "$l" | cut -d' ' -f4))"
  done
  local lm lb dm=- db=- dc=- drb=-
  lm=$(cut -d' ' -f1 "$l" | median)
  lb=$(cut -d' ' -f1 "$l" | best)
  if [ -n "$have" ]; then
    dm=$(cut -d' ' -f1 "$d" | median)
    db=$(cut -d' ' -f1 "$d" | best)
    dc=$(tail -n 1 "$d" | cut -d' ' -f2)
    drb=$(tail -n 1 "$d" | cut -d' ' -f3)
  else
    echo "$label: the damper binary has no bench scene '$scene' yet (damper bench --scene $scene runs nothing): LAMMPS alone"
  fi
  ROWS+=("$label $scene|$grains|$steps|$dm|$lm|$db|$lb|$dc / $(tail -n 1 "$l" | cut -d' ' -f2)|$drb / $(tail -n 1 "$l" | cut -d' ' -f3)")
}

if [ "$ONLY" != 3d ]; then
  compare 2D 1000 dense-100 $HERE/dense2d.in "$STEPS2D" "$REPEAT" ""
fi
if [ "$ONLY" != 2d ]; then
  compare 3D 10000 "$SCENE3D" $HERE/shaken3d.in "$STEPS3D" "$REPEAT3D" "--warmup $WARMUP3D" -var warmup "$WARMUP3D"
fi

echo
echo "machine after: $(uptime | sed 's/.*load/load/')"
echo
ratio() { awk -v d="$1" -v l="$2" 'BEGIN { if (d == "-") print "-"; else printf "%.2f×", d / l }'; }
printf '| %-14s | %5s | %5s | %11s | %11s | %7s | %11s | %11s | %7s | %15s | %15s |\n' \
  scene N steps "damper" "LAMMPS" ratio "damper best" "LAMMPS best" ratio "contacts/grain" "rebuilds/100"
echo "|----------------|-------|-------|-------------|-------------|--------|-------------|-------------|--------|-----------------|-----------------|"
for row in "${ROWS[@]}"; do
  IFS='|' read -r scene n steps dm lm db lb c b <<<"$row"
  printf '| %-14s | %5s | %5s | %11s | %11s | %7s | %11s | %11s | %7s | %15s | %15s |\n' \
    "$scene" "$n" "$steps" "$dm" "$lm" "$(ratio "$dm" "$lm")" "$db" "$lb" "$(ratio "$db" "$lb")" "$c" "$b"
done
echo "particle-steps per second, one core each: medians and best of the repetitions; ratio = damper / LAMMPS."
echo "contacts per grain (grain pairs) and neighbour rebuilds per 100 steps: damper / LAMMPS, last run."
