#!/usr/bin/env bash
# Stop the private SLURM that .ci/slurm-up.sh DIR started: cancel what is still queued or running,
# then stop slurmd, slurmctld and munged by the pids in DIR (never by name: other SLURMs on the machine
# are left alone). Safe to run twice or on a half-started DIR.
set -uo pipefail
DIR=${1:?usage: slurm-down.sh DIR}
[ -d "$DIR" ] || exit 0
DIR=$(cd "$DIR" && pwd)
PATH=$PATH:/usr/sbin:/sbin
if [ -f "$DIR/slurm.conf" ] && [ -f "$DIR/slurmctld.pid" ]; then
  SLURM_CONF="$DIR/slurm.conf" timeout 10 scancel --full --quiet --user "$(id -un)" 2>/dev/null || true
fi
stop_pid() {  # stop_pid PIDFILE NAME: TERM, wait up to 10 s, then KILL
  local pidfile=$1 name=$2 pid
  [ -s "$pidfile" ] || return 0
  pid=$(cat "$pidfile")
  if kill -0 "$pid" 2>/dev/null && grep -q "$name" "/proc/$pid/cmdline" 2>/dev/null; then
    kill -TERM "$pid" 2>/dev/null
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null
  fi
  rm -f "$pidfile"
}
stop_pid "$DIR/slurmd.pid" slurmd
stop_pid "$DIR/slurmctld.pid" slurmctld
stop_pid "$DIR/munge/munged.pid" munged
exit 0
