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
#   STEPS2D   timed steps in 2D (20000: long enough to average a shared machine's bursts),
#             STEPS3D timed steps in 3D (1000)
#   WARMUP3D  driving cycles before timing in 3D, both programs (4)
#   SCENE3D   the 3D damper bench scene (shaken3d)
#   SKIN      LAMMPS's neighbour skin [m] (default in the inputs: 0.0027, damper's initial skin)
#   ONLY      2d or 3d to run one of them
#   QUIET     wait before each repetition until fewer than this many cores are busy (e.g. 0.2;
#             default: do not wait), at most QUIET_TIMEOUT seconds (1800)
# The machine's load (uptime) is printed before and after; for each run the cores busy during it
# (from /proc/stat, this run included: 1.0 is a quiet machine), the host's steal (the share of
# the time the machine wanted to run that a virtual machine's host gave to other guests: above
# ~2 % that run's rate is low) and LAMMPS's own "CPU use" of its timed run (below ~95 % another
# process took the core and the numbers are low).
set -euo pipefail

cd "$(dirname "$0")/../.."
HERE=designs/lammps
REPEAT=${REPEAT:-3}
REPEAT3D=${REPEAT3D:-1}
STEPS2D=${STEPS2D:-20000}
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
  local skin=()
  [ -z "${SKIN:-}" ] || skin=(-var skin "$SKIN")
  (cd "$WORK" && "$LMP" -in "$OLDPWD/$input" -var steps "$steps" "${skin[@]}" "$@" \
    -log log.lammps -echo none -screen none)
  awk -v steps="$steps" '
    /^Loop time of/ { wall = $4; n = $(NF - 1); s = $(NF - 4); cpg = last[3] }
    /CPU use with/  { cpu = $1 }
    /^Neighbor list builds/ { builds = $NF }
    $1 ~ /^[0-9]+$/ && NF >= 3 { split($0, last) }
    END { printf "%.4e %.3f %.1f %s\n", n * s / wall, cpg, 100 * builds / s, cpu }
  ' "$WORK/log.lammps"
}

# Jiffies of all CPUs, total and idle; the cores busy since such a sample.
jiffies() { awk '/^cpu / { t = 0; for (i = 2; i <= NF; i++) t += $i; print t, $5 + $6 }' /proc/stat; }
busy_since() { # "total idle" of an earlier sample
  awk -v a="$1" -v b="$(jiffies)" -v c="$CORES" \
    'BEGIN { split(a, x, " "); split(b, y, " "); printf "%.2f", (1 - (y[2] - x[2]) / (y[1] - x[1] + 1e-9)) * c }'
}
# Ticks run (user nice system irq softirq) and stolen by the host; the share of the time the
# machine wanted to run that the host held it back since such a sample (as `damper bench`'s
# host steal: above 2 % the rates of that run are low).
cpu_ticks() { awk '/^cpu / { print $2 + $3 + $4 + $7 + $8, $9 }' /proc/stat; }
steal_since() { # "busy steal" of an earlier sample
  awk -v a="$1" -v b="$(cpu_ticks)" \
    'BEGIN { split(a, x, " "); split(b, y, " "); s = y[2] - x[2]; r = y[1] - x[1] + s;
             v = 0; if (r > 0) v = 100 * s / r; printf "%.1f%%", v }'
}
wait_quiet() {
  [ -n "${QUIET:-}" ] || return 0
  local start=$SECONDS s b
  while :; do
    s=$(jiffies)
    sleep 3
    b=$(busy_since "$s")
    awk -v b="$b" -v q="$QUIET" 'BEGIN { exit !(b < q) }' && return 0
    if ((SECONDS - start > ${QUIET_TIMEOUT:-1800})); then
      echo "machine not quiet after ${QUIET_TIMEOUT:-1800} s ($b cores busy): running anyway"
      return 0
    fi
  done
}

median() { sort -g | awk '{ v[NR] = $1 } END { printf "%.3e\n", (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }'; }

echo "machine: $CORES cores, $(uptime | sed 's/.*load/load/')"
# The processor: ratios measured on different CPUs (a Zen 1 against a later core) differ.
CPU=$(awk -F': *' '/^model name/ {n=$2} /^cpu family/ {f=$2} /^model\t/ {m=$2} /^$/ {exit} END {printf "%s (family %s, model %s)", n, f, m}' /proc/cpuinfo 2>/dev/null || true)
L3=$(cat /sys/devices/system/cpu/cpu0/cache/index3/size 2>/dev/null || true)
echo "CPU:     ${CPU:-unknown}${L3:+, L3 $L3}"
echo "damper:  $("$DAMPER" --version)  ($DAMPER)"
echo "LAMMPS:  $("$LMP" -h | sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' | head -n 1) ($(command -v "$LMP")), 1 process, OMP_NUM_THREADS=1"
echo

# Runs one scene pair REPEAT times, damper and LAMMPS alternating, and appends a table row:
# scene|N|steps|damper median|LAMMPS median|ratio median|ratio range|contacts|rebuilds. The ratio
# is taken per repetition (each damper run with the LAMMPS run right after it), then its median.
ROWS=()
compare() { # label grains damper-scene lammps-input steps repeat warmup-option lammps-vars…
  local label=$1 grains=$2 scene=$3 input=$4 steps=$5 repeat=$6 warm=$7
  shift 7
  local d="$WORK/$label.damper" l="$WORK/$label.lammps" q="$WORK/$label.ratio" have=1
  : >"$d"
  : >"$l"
  : >"$q"
  # Does the binary know the scene? (one step, no warm-up: cheap)
  if [ -z "$(damper_run "$scene" 1 --warmup 0 || true)" ]; then have=""; fi
  local s0 t0 bd=- bl sd=- sl pd=- pl
  for r in $(seq 1 "$repeat"); do
    wait_quiet
    if [ -n "$have" ]; then
      s0=$(jiffies)
      t0=$(cpu_ticks)
      damper_run "$scene" "$steps" $warm >>"$d"
      bd=$(busy_since "$s0")
      sd=$(steal_since "$t0")
      pd=$(tail -n 1 "$d" | cut -d' ' -f1)
    fi
    s0=$(jiffies)
    t0=$(cpu_ticks)
    lammps_run "$input" "$steps" "$@" >>"$l"
    bl=$(busy_since "$s0")
    sl=$(steal_since "$t0")
    pl=$(tail -n 1 "$l" | cut -d' ' -f1)
    [ -z "$have" ] || awk -v d="$pd" -v l="$pl" 'BEGIN { printf "%.3f\n", d / l }' >>"$q"
    echo "$label run $r/$repeat: damper $pd, LAMMPS $pl particle-steps/s$([ -z "$have" ] || echo ", ratio $(tail -n 1 "$q")");" \
      "cores busy $bd / $bl of $CORES; host steal $sd / $sl; LAMMPS CPU use $(tail -n 1 "$l" | cut -d' ' -f4)"
  done
  local lm dm=- rm=- rr=- dc=- drb=-
  lm=$(cut -d' ' -f1 "$l" | median)
  if [ -n "$have" ]; then
    dm=$(cut -d' ' -f1 "$d" | median)
    rm=$(median <"$q" | awk '{ printf "%.2f×", $1 }')
    rr=$(sort -g "$q" | awk 'NR == 1 { a = $1 } { b = $1 } END { printf "%.2f–%.2f", a, b }')
    dc=$(tail -n 1 "$d" | cut -d' ' -f2)
    drb=$(tail -n 1 "$d" | cut -d' ' -f3)
  else
    echo "$label: the damper binary has no bench scene '$scene' yet (damper bench --scene $scene runs nothing): LAMMPS alone"
  fi
  ROWS+=("$label $scene|$grains|$steps|$dm|$lm|$rm|$rr|$dc / $(tail -n 1 "$l" | cut -d' ' -f2)|$drb / $(tail -n 1 "$l" | cut -d' ' -f3)")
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
printf '| %-14s | %5s | %5s | %11s | %11s | %7s | %11s | %15s | %15s |\n' \
  scene N steps "damper" "LAMMPS" ratio "range" "contacts/grain" "rebuilds/100"
echo "|----------------|-------|-------|-------------|-------------|---------|-------------|-----------------|-----------------|"
for row in "${ROWS[@]}"; do
  IFS='|' read -r scene n steps dm lm rm rr c b <<<"$row"
  printf '| %-14s | %5s | %5s | %11s | %11s | %7s | %13s | %15s | %15s |\n' "$scene" "$n" "$steps" "$dm" "$lm" "$rm" "$rr" "$c" "$b"
done
echo "particle-steps per second, one core each, medians of the repetitions; ratio = damper / LAMMPS, the"
echo "median (range) of the repetitions' ratios. contacts per grain (grain pairs) and neighbour rebuilds"
echo "per 100 steps: damper / LAMMPS, last run."
