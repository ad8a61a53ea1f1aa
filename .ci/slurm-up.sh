#!/usr/bin/env bash
# Start a private single-node SLURM (munged + slurmctld + slurmd) for the SLURM executor test.
#
#   bash .ci/slurm-up.sh DIR      -> writes DIR/slurm.conf, starts the daemons, waits until the node is idle
#   export SLURM_CONF=DIR/slurm.conf   (every SLURM client - sbatch, squeue, sinfo - then talks to it)
#   bash .ci/slurm-down.sh DIR    -> stops them again
#
# Everything lives in DIR: its own munge key and socket, spool/state directories, logs, pid files, and two
# free TCP ports on 127.0.0.1, so it neither needs nor touches a system-wide SLURM or munge. Made for a
# container without systemd or a writable cgroup tree: proctrack/linuxproc, task/none,
# jobacct_gather/none. No slurmdbd: snakemake-executor-plugin-slurm can follow jobs with `squeue` when
# MinJobAge is at least 3x its first status-check interval (plugin source: get_min_job_age,
# should_recommend_squeue_status_command), and finished jobs are recorded by jobcomp/filetxt in
# DIR/jobcomp.txt, which the test reads as SLURM's own record of what ran. Needs Debian's slurm-wlm and
# munge (.ci/install-system-deps.sh installs them); runs the daemons as the calling user (root in CI).
# Exit status: 0 = node idle and accepting jobs; 1 = could not start (the reason is printed; daemons
# that did start are stopped again).
set -euo pipefail
DIR=${1:?usage: slurm-up.sh DIR}
mkdir -p "$DIR"
DIR=$(cd "$DIR" && pwd)
TIMEOUT_S=${SLURM_UP_TIMEOUT_S:-120}

fail() {
  echo "slurm-up: $*" >&2
  for f in slurmctld.log slurmd.log munged.log; do
    [ -s "$DIR/$f" ] && { echo "--- tail of $DIR/$f" >&2; tail -n 15 "$DIR/$f" >&2; }
  done
  bash "$(dirname "$0")/slurm-down.sh" "$DIR" >/dev/null 2>&1 || true
  exit 1
}

for exe in munged mungekey slurmctld slurmd sinfo sbatch squeue; do
  command -v "$exe" >/dev/null 2>&1 || PATH=$PATH:/usr/sbin:/sbin
  command -v "$exe" >/dev/null 2>&1 || fail "'$exe' not found (install slurm-wlm and munge: bash .ci/install-system-deps.sh)"
done

free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1]); s.close()'; }
CTLD_PORT=$(free_port)
SLURMD_PORT=$(free_port)
while [ "$SLURMD_PORT" = "$CTLD_PORT" ]; do SLURMD_PORT=$(free_port); done

HOST=$(hostname -s)
USER_NAME=$(id -un)
mkdir -p "$DIR/munge" "$DIR/state" "$DIR/spool/$HOST" "$DIR/tmp"
chmod 700 "$DIR/munge"

# --- munge: private key and socket ---
[ -s "$DIR/munge/munge.key" ] || mungekey --create --keyfile="$DIR/munge/munge.key" --bits=1024 >/dev/null 2>&1 \
  || dd if=/dev/urandom of="$DIR/munge/munge.key" bs=128 count=1 status=none
chmod 400 "$DIR/munge/munge.key"
MUNGE_SOCKET="$DIR/munge/munge.socket"
munged --force --socket="$MUNGE_SOCKET" --key-file="$DIR/munge/munge.key" \
  --pid-file="$DIR/munge/munged.pid" --log-file="$DIR/munged.log" --seed-file="$DIR/munge/munged.seed" \
  || fail "munged did not start"
for _ in $(seq 50); do [ -S "$MUNGE_SOCKET" ] && break; sleep 0.1; done
munge --socket="$MUNGE_SOCKET" -n </dev/null | unmunge --socket="$MUNGE_SOCKET" >/dev/null 2>&1 \
  || fail "munge credential round trip failed"

# --- slurm.conf for this host: CPUs, sockets, cores and memory as slurmd itself detects them ---
NODE_HW=$(slurmd -C | head -n 1 | sed -e 's/^NodeName=[^ ]* //')
[ -n "$NODE_HW" ] || fail "slurmd -C printed no node description"
cat >"$DIR/slurm.conf" <<EOF
# written by .ci/slurm-up.sh for a private single-node test cluster on $HOST
ClusterName=insectmodel-test
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=$USER_NAME
SlurmdUser=$USER_NAME
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$MUNGE_SOCKET
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool/%n
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/slurmctld.log
SlurmdLogFile=$DIR/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
TmpFS=$DIR/tmp
# no cgroups in a container: track job processes by parent pid, no task binding or accounting sampling
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
MailProg=/bin/true
SwitchType=switch/none
LaunchType=launch/slurm
# schedule cores and memory (the profile's threads and mem_mb are real requests here)
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
# finished jobs stay visible to squeue for 10 min (the executor's squeue status needs >= 3x its
# first status-check interval); every finished job is written to jobcomp.txt
MinJobAge=600
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$DIR/jobcomp.txt
ReturnToService=2
KillWait=5
InactiveLimit=0
Waittime=0
NodeName=$HOST NodeAddr=127.0.0.1 $NODE_HW State=UNKNOWN
PartitionName=main Nodes=$HOST Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
export SLURM_CONF="$DIR/slurm.conf"

# snakemake-executor-plugin-slurm-jobstep starts each job inside its allocation with `srun`, after removing
# every SLURM_* variable but the job's identity from srun's environment - SLURM_CONF included - because on
# a real cluster the clients find /etc/slurm/slurm.conf. This private cluster has no system-wide
# slurm.conf (and must not write one), so DIR/bin/srun puts SLURM_CONF back; callers prepend DIR/bin to PATH
# (sbatch --export=ALL carries PATH into the job).
mkdir -p "$DIR/bin"
SRUN=$(command -v srun)
printf '#!/bin/sh\nSLURM_CONF=%s exec %s "$@"\n' "$SLURM_CONF" "$SRUN" >"$DIR/bin/srun"
chmod 755 "$DIR/bin/srun"

slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"

# --- wait until the node is idle ---
state=""
for _ in $(seq $((TIMEOUT_S * 2))); do
  state=$(sinfo -h -N -n "$HOST" -o '%T' 2>/dev/null | head -n 1 || true)
  [ "$state" = "idle" ] && break
  sleep 0.5
done
[ "$state" = "idle" ] || fail "node $HOST not idle after ${TIMEOUT_S} s (state: '${state:-no answer}')"

# --- one trivial job end to end: submission, launch on slurmd, completion ---
out="$DIR/tmp/probe.out"
jid=$(timeout "$TIMEOUT_S" sbatch --parsable --wait -o "$out" -t 1 --mem 10 --wrap "env -u SLURM_CONF PATH=$DIR/bin:\$PATH srun -n1 echo slurm-probe-ok" 2>"$DIR/tmp/probe.err") \
  || fail "probe job failed or did not finish within ${TIMEOUT_S} s: $(cat "$DIR/tmp/probe.err")"
grep -q slurm-probe-ok "$out" || fail "probe job $jid wrote no output"
echo "slurm-up: node $HOST idle ($NODE_HW), probe job $jid completed"
echo "slurm-up: export SLURM_CONF=$SLURM_CONF PATH=$DIR/bin:\$PATH"
