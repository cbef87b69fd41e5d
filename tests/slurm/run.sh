#!/usr/bin/env bash
# A real Slurm test: start a single-node Slurm cluster on localhost
# (Debian's slurm-wlm and munge; root), run a 4-shard `fitfactor submit --slurm` job array plus its
# dependent merge, and check the merged results equal a single-process scan byte for byte.
# Usage: tests/slurm/run.sh path/to/fitfactor   (installs nothing; .ci/run installs the packages)
set -euo pipefail
FF=$(readlink -f "${1:?usage: run.sh path/to/fitfactor}")
command -v slurmctld >/dev/null || { echo "slurm-wlm is not installed" >&2; exit 1; }
WORK=$(mktemp -d /tmp/ff-slurm.XXXXXX)
HOST=$(hostname -s)
cleanup() {
  scancel --quiet --user=root 2>/dev/null || true
  pkill -x slurmd 2>/dev/null || true
  pkill -x slurmctld 2>/dev/null || true
}
trap cleanup EXIT

# --- munge
mkdir -p /etc/munge /run/munge /var/log/munge /var/lib/munge
if [ ! -s /etc/munge/munge.key ]; then dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none; fi
chown -R munge:munge /etc/munge /run/munge /var/log/munge /var/lib/munge
chmod 700 /etc/munge; chmod 400 /etc/munge/munge.key
pgrep -x munged >/dev/null || runuser -u munge -- /usr/sbin/munged --force
sleep 1
munge -n | unmunge >/dev/null

# --- slurm, one node, no cgroups
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=fitfactor-ci
SlurmctldHost=${HOST}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
NodeName=${HOST} CPUs=$(nproc) State=UNKNOWN
PartitionName=ci Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
pkill -x slurmd 2>/dev/null || true; pkill -x slurmctld 2>/dev/null || true; sleep 1
slurmctld -c
slurmd -c
for _ in $(seq 60); do
  sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed)' && break
  sleep 1
done
sinfo

# --- the campaign: a small quasi-circular set keeps this quick
cd "$WORK"
printf 'mass1,mass2,spin1z,spin2z\n' > bank.csv
for m1 in 12 13 14 15 16 17; do for m2 in 11 12 13; do
  [ "$m1" -ge "$m2" ] && printf '%s,%s,0,0\n' "$m1" "$m2" >> bank.csv
done; done
"$FF" --quiet inject grid --mass1 12.5,13.5,14.5,15.5 --mass2 11.5,12.5 --approximant IMRPhenomD --f-lower 20 --out inj.csv
ARGS="--f-lower 20 --sample-rate 2048"
"$FF" --quiet scan --bank bank.csv --injections inj.csv --out single $ARGS
"$FF" submit --slurm --bank bank.csv --injections inj.csv --out cluster --shards 4 --scan-args "$ARGS"
for _ in $(seq 300); do
  [ -z "$(squeue -h 2>/dev/null)" ] && break
  sleep 1
done
squeue || true
cat cluster/submit/*.log 2>/dev/null | tail -20 || true
cmp single/results.csv cluster/merged/results.csv
echo "slurm: 4-shard array + merge equals the single-process scan"
