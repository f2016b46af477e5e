#!/usr/bin/env bash
# A real one-node Slurm on this machine, for the tests of `doppel batch --slurm` and
# `doppel bench-paper --slurm`: munged, slurmctld and slurmd (Debian's slurm-wlm 22.05), every
# file of theirs in one folder, nothing of the system's touched.
#
#   scripts/slurm-local.sh start   writes DIR/slurm.conf, starts the daemons, waits until sinfo
#                                  shows the node idle; prints `export SLURM_CONF=...`
#   scripts/slurm-local.sh stop    cancels every job, stops the daemons, removes DIR
#   scripts/slurm-local.sh status  sinfo and squeue of the running set-up
#
# DIR is $DOPPEL_SLURM_DIR (default /tmp/doppel-slurm). The clients (sbatch, squeue, scontrol)
# find the set-up through SLURM_CONF=DIR/slurm.conf. No cgroups are needed: processes are tracked
# by their parent (proctrack/linuxproc) and not bound to cores (task/none). The daemons run as
# the user who starts them (root on CI), and so do the jobs.
set -euo pipefail

dir="${DOPPEL_SLURM_DIR:-/tmp/doppel-slurm}"
ctld_port="${DOPPEL_SLURM_CTLD_PORT:-6817}"
slurmd_port="${DOPPEL_SLURM_SLURMD_PORT:-6818}"
node="$(hostname -s)"
export SLURM_CONF="$dir/slurm.conf"
# A Unix socket's path has at most 108 bytes, less than a test's folder may take: munge's socket
# and slurmd's spool (its steps' sockets) live in a short folder named after DIR.
socket_dir="/tmp/doppel-slurm-$(printf '%s' "$dir" | md5sum | cut -c1-12)"
socket="$socket_dir/munge.socket"

log() { printf 'slurm-local: %s\n' "$*" >&2; }
die() { log "$*"; exit 1; }

# SIGTERM to every daemon at once (each takes about 2 s to end), then SIGKILL to any left after 5 s.
stop_daemons() {
  local pids=() file pid
  for file in "$@"; do
    pid="$(cat "$file" 2>/dev/null || true)"
    [[ -n $pid ]] && kill "$pid" 2>/dev/null && pids+=("$pid")
  done
  for _ in $(seq 50); do
    local alive=0
    for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    ((alive)) || break
    sleep 0.1
  done
  for pid in "${pids[@]}"; do kill -9 "$pid" 2>/dev/null || true; done
}

stop() {
  [[ -d $dir ]] || { log "nothing to stop ($dir does not exist)"; return 0; }
  if [[ -f $SLURM_CONF ]] && command -v scancel >/dev/null; then
    timeout 10 scancel --user="$(id -un)" 2>/dev/null || true
  fi
  stop_daemons "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/munge/munged.pid"
  rm -rf "$dir" "$socket_dir"
  log "stopped"
}

start() {
  for tool in munged slurmctld slurmd sinfo sbatch; do
    command -v "$tool" >/dev/null || die "$tool is not installed (scripts/bootstrap.sh installs munge, slurmctld, slurmd, slurm-client)"
  done
  if [[ -f $dir/slurmctld.pid ]] && kill -0 "$(cat "$dir/slurmctld.pid")" 2>/dev/null; then
    die "already running in $dir (stop it first: $0 stop)"
  fi
  rm -rf "$dir" "$socket_dir"
  mkdir -p "$dir"/{munge,ctld} "$socket_dir/spool"
  # munged wants its socket's folder reachable by every user, and no one else writing there.
  chmod 755 "$dir" "$socket_dir"
  chmod 700 "$dir/munge"

  # munge: a fresh key of our own, its socket in our folder.
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$dir/munge/munge.key"
  munged --force --key-file="$dir/munge/munge.key" --socket="$socket" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed" ||
    die "munged did not start: $(tail -n 5 "$dir/munge/munged.log" 2>/dev/null)"

  local cpus mem_mb user
  cpus="$(nproc)"
  mem_mb="$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))"
  user="$(id -un)"
  cat >"$SLURM_CONF" <<EOF
# Written by scripts/slurm-local.sh: a one-node cluster on $node for doppel's tests.
ClusterName=doppel-local
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$dir/ctld
SlurmdSpoolDir=$socket_dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
# Finished jobs stay known to scontrol for 5 minutes (the batch's progress reads their state).
MinJobAge=300
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF

  slurmctld -i || die "slurmctld did not start: $(tail -n 5 "$dir/slurmctld.log" 2>/dev/null)"
  slurmd || die "slurmd did not start: $(tail -n 5 "$dir/slurmd.log" 2>/dev/null)"

  local state=""
  for _ in $(seq 120); do
    state="$(sinfo -h -n "$node" -o %T 2>/dev/null || true)"
    [[ $state == idle ]] && break
    sleep 0.5
  done
  if [[ $state != idle ]]; then
    log "node $node is '${state:-unknown}', not idle, after 60 s; slurmctld.log:"
    tail -n 20 "$dir/slurmctld.log" >&2 || true
    log "slurmd.log:"
    tail -n 20 "$dir/slurmd.log" >&2 || true
    stop
    exit 1
  fi
  log "node $node idle with $cpus CPUs; partition 'local' (default)"
  echo "export SLURM_CONF=$SLURM_CONF"
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  status) sinfo; squeue ;;
  *) echo "usage: $0 start|stop|status  (folder: \$DOPPEL_SLURM_DIR, default /tmp/doppel-slurm)" >&2; exit 2 ;;
esac
