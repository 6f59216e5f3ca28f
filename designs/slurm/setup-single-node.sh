#!/bin/bash
# A single-node Slurm on this machine, from Debian's packages (README "Slurm on one node").
#
#   sudo bash designs/slurm/setup-single-node.sh          # install, configure, start, wait idle
#   sudo bash designs/slurm/setup-single-node.sh --stop   # stop slurmd, slurmctld, munged
#
# For a fresh Debian machine (bookworm: slurm-wlm 22.05, munge 0.5) without systemd, as root.
# It installs slurm-wlm and munge, writes a minimal /etc/slurm/slurm.conf for this one node
# (CPUs from nproc, memory from /proc/meminfo), creates the munge key if there is none, starts
# munged, slurmctld and slurmd directly (no systemd), and waits until `sinfo` shows the node
# idle. Rerunnable: what is installed, configured or running is kept (a changed slurm.conf
# restarts the Slurm daemons). Logs: /var/log/slurm/, /var/log/munge/.
set -euo pipefail

if [ "$(id -u)" != 0 ]; then
  echo "error: needs root (it installs packages and starts the munge and Slurm daemons)" >&2
  exit 1
fi

NODE=$(hostname -s)
CONF=/etc/slurm/slurm.conf
RUNDIR=/run/slurm
CTLD_PID=$RUNDIR/slurmctld.pid
SLURMD_PID=$RUNDIR/slurmd.pid
MUNGE_PID=/run/munge/munged.pid

alive() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

# Stops the daemon whose pid file is $1 (by its process id) and waits for it to exit.
stop_daemon() { # pidfile name
  if alive "$1"; then
    local pid
    pid=$(cat "$1")
    kill "$pid"
    for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    if kill -0 "$pid" 2>/dev/null; then echo "error: $2 (pid $pid) did not stop" >&2; return 1; fi
    echo "stopped $2 (pid $pid)"
  else
    echo "$2 is not running"
  fi
  rm -f "$1"
}

if [ "${1:-}" = --stop ]; then
  stop_daemon "$SLURMD_PID" slurmd
  stop_daemon "$CTLD_PID" slurmctld
  stop_daemon "$MUNGE_PID" munged
  exit 0
elif [ $# -gt 0 ]; then
  echo "usage: $0 [--stop]" >&2
  exit 2
fi

# 1. Packages (from the distribution).
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null ||
  ! command -v sbatch >/dev/null; then
  echo "installing slurm-wlm and munge"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi

# 2. The munge key (the package's post-install usually makes one).
if [ ! -s /etc/munge/munge.key ]; then
  echo "creating /etc/munge/munge.key"
  mungekey --create --keyfile=/etc/munge/munge.key
  stop_daemon "$MUNGE_PID" munged >/dev/null # a running munged holds the old key
fi
chown munge:munge /etc/munge/munge.key
chmod 0400 /etc/munge/munge.key

# 3. munged, as the munge user.
mkdir -p /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge
chmod 0755 /run/munge
if ! alive "$MUNGE_PID"; then
  runuser -u munge -- /usr/sbin/munged
  echo "started munged (pid $(cat "$MUNGE_PID"))"
fi
munge -n | unmunge >/dev/null || { echo "error: munge does not work (see /var/log/munge/munged.log)" >&2; exit 1; }

# 4. slurm.conf for this one node.
CPUS=$(nproc)
MEM_MB=$(awk '/^MemTotal:/ { print int($2 / 1024) }' /proc/meminfo)
mkdir -p /etc/slurm "$RUNDIR" /var/lib/slurm/slurmctld /var/lib/slurm/slurmd /var/log/slurm
chown slurm:slurm "$RUNDIR" /var/lib/slurm/slurmctld /var/log/slurm
NEW=$(mktemp)
trap 'rm -f "$NEW"' EXIT
cat >"$NEW" <<EOF
# Written by designs/slurm/setup-single-node.sh: one node, no accounting, no cgroups.
ClusterName=damper
SlurmctldHost=$NODE
SlurmUser=slurm
AuthType=auth/munge
StateSaveLocation=/var/lib/slurm/slurmctld
SlurmdSpoolDir=/var/lib/slurm/slurmd
SlurmctldPidFile=$CTLD_PID
SlurmdPidFile=$SLURMD_PID
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
# Without a default a job asking for no memory would be given the whole node.
DefMemPerCPU=$((MEM_MB / CPUS))
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MailProg=/bin/true
NodeName=$NODE CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=main Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
RESTART=""
if ! cmp -s "$NEW" "$CONF"; then
  install -m 0644 "$NEW" "$CONF"
  echo "wrote $CONF (node $NODE: $CPUS CPUs, $MEM_MB MB)"
  RESTART=1
fi

# 5. slurmctld and slurmd (they fork into the background and write their pid files).
if [ -n "$RESTART" ]; then
  stop_daemon "$SLURMD_PID" slurmd >/dev/null
  stop_daemon "$CTLD_PID" slurmctld >/dev/null
fi
if ! alive "$CTLD_PID"; then
  slurmctld
  for _ in $(seq 1 50); do alive "$CTLD_PID" && break; sleep 0.2; done
  alive "$CTLD_PID" || { echo "error: slurmctld did not start (see /var/log/slurm/slurmctld.log)" >&2; exit 1; }
  echo "started slurmctld (pid $(cat "$CTLD_PID"))"
fi
if ! alive "$SLURMD_PID"; then
  slurmd
  for _ in $(seq 1 50); do alive "$SLURMD_PID" && break; sleep 0.2; done
  alive "$SLURMD_PID" || { echo "error: slurmd did not start (see /var/log/slurm/slurmd.log)" >&2; exit 1; }
  echo "started slurmd (pid $(cat "$SLURMD_PID"))"
fi

# 6. Wait until the node is idle (a node left down or drained by an earlier run is resumed).
for i in $(seq 1 60); do
  STATE=$(sinfo -h -N -n "$NODE" -o %T 2>/dev/null | head -n 1 || true)
  case "$STATE" in
    idle | mixed | allocated) break ;; # up (a rerun may find jobs running)
    down* | drain* | drained*)
      [ "$i" = 5 ] && scontrol update NodeName="$NODE" State=RESUME 2>/dev/null || true ;;
  esac
  sleep 1
done
sinfo
if ! [[ "$STATE" =~ ^(idle|mixed|allocated)$ ]]; then
  echo "error: node $NODE is '$STATE', not idle, after 60 s (see /var/log/slurm/)" >&2
  exit 1
fi
echo "Slurm is up: node $NODE $STATE ($CPUS CPUs, $MEM_MB MB)"
