#!/bin/bash
# A real single-node Slurm (Debian's slurmctld + slurmd + munge) in a temporary folder, for tests and
# for trying `fruitcover experiment --slurm` on one machine. No systemd: the daemons are started
# here and stopped by their pid files.
#
#   scripts/slurm-local.sh up   [DIR]   start; prints `export SLURM_CONF=DIR/slurm.conf`
#   scripts/slurm-local.sh down [DIR]   stop every daemon it started (also after a failed `up`)
#   scripts/slurm-local.sh status [DIR]
#
# DIR defaults to $FRUITCOVER_SLURM_DIR or /tmp/fruitcover-slurm. Needs root (slurmd runs the jobs
# as their submitting user) and the packages slurmctld slurmd slurm-client munge. The clients
# (sbatch, squeue, scontrol) find this cluster through SLURM_CONF. Slurm's ports 6817/6818 are
# fixed: one such cluster per machine.
set -euo pipefail

action=${1:-}
dir=${2:-${FRUITCOVER_SLURM_DIR:-/tmp/fruitcover-slurm}}

usage() { sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
die() { echo "slurm-local: $*" >&2; exit 1; }

stop_pid_file() {  # name pidfile: SIGTERM, then SIGKILL after 10 s
  local name=$1 file=$2 pid
  [[ -s $file ]] || return 0
  pid=$(cat "$file")
  if kill -0 "$pid" 2>/dev/null; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    if kill -0 "$pid" 2>/dev/null; then
      echo "slurm-local: $name ($pid) did not stop on SIGTERM; killing it" >&2
      kill -9 "$pid" 2>/dev/null || true
    fi
  fi
  rm -f "$file"
}

down() {
  [[ -d $dir ]] || return 0
  stop_pid_file slurmd "$dir/run/slurmd.pid"
  stop_pid_file slurmctld "$dir/run/slurmctld.pid"
  stop_pid_file munged "$dir/munge/munged.pid"
  echo "slurm-local: stopped (logs kept in $dir/log)" >&2
}

write_conf() {
  local host
  host=$(hostname -s)
  cat >"$dir/slurm.conf" <<EOF
# A single-node cluster for tests (written by scripts/slurm-local.sh).
ClusterName=fruitcover-local
SlurmctldHost=$host
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket.2
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/log/jobcomp.txt
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
SchedulerType=sched/backfill
MinJobAge=600
KillWait=5
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
EOF
}

up() {
  [[ $(id -u) -eq 0 ]] || die "needs root (slurmd runs jobs as their users)"
  for program in munged mungekey slurmctld slurmd sbatch sinfo; do
    command -v "$program" >/dev/null || die "$program is missing: apt-get install slurmctld slurmd slurm-client munge"
  done
  if [[ -s $dir/run/slurmctld.pid ]] && kill -0 "$(cat "$dir/run/slurmctld.pid")" 2>/dev/null; then
    die "already up in $dir (scripts/slurm-local.sh down $dir first)"
  fi
  mkdir -p "$dir"/{state,spool,run,log,munge}
  chmod 755 "$dir"
  # munge: its own key, socket, pid and log in DIR/munge, run as the munge user.
  chown munge:munge "$dir/munge"
  chmod 755 "$dir/munge"  # clients (sbatch as any user) must reach the socket; the key stays 0600
  [[ -s $dir/munge/munge.key ]] || runuser -u munge -- mungekey --create --keyfile="$dir/munge/munge.key"
  runuser -u munge -- munged --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket.2" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed"
  write_conf
  export SLURM_CONF=$dir/slurm.conf
  slurmctld -f "$SLURM_CONF"
  slurmd -f "$SLURM_CONF"
  # The node reports itself a moment after slurmd starts.
  local state=""
  for _ in $(seq 150); do
    state=$(sinfo -h -N -o %t 2>/dev/null | head -n1 || true)
    [[ $state == idle ]] && break
    sleep 0.2
  done
  if [[ $state != idle ]]; then
    echo "slurm-local: the node is '${state:-not reporting}' after 30 s; the logs:" >&2
    tail -n 20 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2 || true
    down
    exit 1
  fi
  echo "slurm-local: up in $dir ($(nproc) CPUs); the clients need:" >&2
  echo "export SLURM_CONF=$SLURM_CONF"
}

case $action in
  up) up ;;
  down) down ;;
  status) SLURM_CONF=$dir/slurm.conf sinfo ;;
  *) usage ;;
esac
