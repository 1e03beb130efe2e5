#!/usr/bin/env bash
# Start a single-node Slurm cluster on this machine (Debian 12: slurm-wlm 22.05, munge 0.5),
# for running Monte Carlo campaigns as array jobs (`tools/slurm/campaign.sh`). Idempotent: if
# `sinfo` already answers, it does nothing. Needs root for the install and the daemons.
# With MXER_SLURM_PIDFILE=FILE it appends the process ids of the daemons it started to FILE
# (stop them with `kill $(cat FILE)`; tools/slurm/local-down.sh FILE does that).
# Recipe and its pitfalls: see README "Campaigns on Slurm" (CR_Core, not CR_Core_Memory, or
# array tasks run one at a time; no accounting, so no sacct).
set -euo pipefail

if command -v sinfo >/dev/null 2>&1 && timeout 5 sinfo -h >/dev/null 2>&1; then
    echo "slurm: already up"; sinfo; exit 0
fi
if ! command -v slurmctld >/dev/null 2>&1; then
    echo "slurm: installing slurm-wlm and munge (apt)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null \
        || { apt-get update >/dev/null && apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null; }
fi

node=$(hostname -s)
cpus=$(nproc)
mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 9 / 10 ))
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=local
SlurmctldHost=${node}(127.0.0.1)
SlurmUser=slurm
AuthType=auth/munge
StateSaveLocation=/var/lib/slurm/slurmctld
SlurmdSpoolDir=/var/lib/slurm/slurmd
SlurmctldPidFile=/run/slurm/slurmctld.pid
SlurmdPidFile=/run/slurm/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
DependencyParameters=kill_invalid_depend
NodeName=${node} NodeAddr=127.0.0.1 CPUs=${cpus} RealMemory=${mem_mb} State=UNKNOWN
PartitionName=debug Nodes=${node} Default=YES MaxTime=INFINITE State=UP
CONF

mkdir -p /run/munge /var/lib/slurm/slurmctld /var/lib/slurm/slurmd /var/log/slurm /run/slurm
chown munge:munge /run/munge
chown -R slurm:slurm /var/lib/slurm/slurmctld /var/log/slurm /run/slurm
[ -f /etc/munge/munge.key ] || { dd if=/dev/urandom of=/etc/munge/munge.key bs=128 count=1 2>/dev/null; chown munge:munge /etc/munge/munge.key; chmod 400 /etc/munge/munge.key; }
started=()
if ! pgrep -x munged >/dev/null; then runuser -u munge -- /usr/sbin/munged; started+=(munged); fi
if ! pgrep -x slurmctld >/dev/null; then slurmctld; started+=(slurmctld); fi
if ! pgrep -x slurmd >/dev/null; then slurmd; started+=(slurmd); fi
if [ -n "${MXER_SLURM_PIDFILE:-}" ]; then
    for d in "${started[@]}"; do pgrep -x "$d" >> "$MXER_SLURM_PIDFILE"; done
fi
for _ in $(seq 1 30); do
    if sinfo -h -o '%T' 2>/dev/null | grep -q idle; then echo "slurm: up"; sinfo; exit 0; fi
    sleep 1
done
echo "slurm: the node did not come up idle within 30 s; see /var/log/slurm/*.log" >&2
sinfo >&2 || true
exit 1
