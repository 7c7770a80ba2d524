#!/usr/bin/env bash
# A real single-node Slurm (issue 24): munged, slurmctld and slurmd from Debian's munge and
# slurm-wlm, configured here in a temporary folder (their own key, ports, state, spool, logs)
# and stopped at the end; scripts/slurm_sweep.sh submits a 4-task array of a small model-mode
# sweep and the merge that depends on it; the merged results.csv must equal a local run's.
#     bash tests/slurm/slurm_sweep_test.sh CLI          # exit 0 pass, 1 fail, 77 skipped
set -euo pipefail
cli=$1
repo=$(cd "$(dirname "$0")/../.." && pwd)
for tool in munged slurmctld slurmd sbatch squeue sinfo; do
  if ! command -v "$tool" > /dev/null && [ ! -x "/usr/sbin/$tool" ]; then
    echo "slurm test: $tool not found (bash scripts/setup.sh installs slurm-wlm and munge): skipped"
    exit 77
  fi
done
export PATH=$PATH:/usr/sbin
t=$(mktemp -d /tmp/trackgrasp-slurm.XXXXXX)
cleanup() {
  # Stop the daemons and wait for them (up to 10 s each, then SIGKILL): nothing outlives the test.
  for file in "$t/slurmd.pid" "$t/slurmctld.pid" "$t/munge/munged.pid"; do
    [ -f "$file" ] || continue
    pid=$(cat "$file")
    kill "$pid" 2> /dev/null || continue
    for _ in $(seq 100); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2> /dev/null || true
  done
  if [ "${keep:-0}" = 1 ]; then echo "slurm test: logs kept in $t"; else rm -rf "$t"; fi
}
trap cleanup EXIT
fail() {
  echo "slurm test: FAILED: $*"
  for log in "$t/slurmctld.log" "$t/slurmd.log" "$t"/sw.shards/slurm-*.out; do
    [ -f "$log" ] && { echo "--- $log"; tail -20 "$log"; }
  done
  keep=1
  exit 1
}
mkdir -p "$t/munge" "$t/state" "$t/spool"
chmod 700 "$t/munge"
head -c 1024 /dev/urandom > "$t/munge/munge.key"
chmod 400 "$t/munge/munge.key"
munged --key-file="$t/munge/munge.key" --socket="$t/munge/munge.socket" \
  --pid-file="$t/munge/munged.pid" --log-file="$t/munge/munged.log" \
  --seed-file="$t/munge/munged.seed" -f || fail "munged did not start"
user=$(id -un)
host=$(hostname -s)
port=$((20000 + $$ % 20000))
cat > "$t/slurm.conf" << CONF
ClusterName=trackgrasp-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=$user
SlurmdUser=$user
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$t/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$t/state
SlurmdSpoolDir=$t/spool
SlurmctldPidFile=$t/slurmctld.pid
SlurmdPidFile=$t/slurmd.pid
SlurmctldLogFile=$t/slurmctld.log
SlurmdLogFile=$t/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
MpiDefault=none
SwitchType=switch/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$t/slurm.conf
slurmctld -i || fail "slurmctld did not start"
slurmd || fail "slurmd did not start"
for _ in $(seq 60); do
  sinfo -h -o %t 2> /dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o %t | grep -q idle || fail "the node never became idle"
echo "slurm test: $(sinfo -h -o '%P %D %t %N') (Slurm $(sinfo -V | cut -d' ' -f2))"
plan=(--vary speed=0.1,0.2 --seeds 3 --set duration=3)
TRACKGRASP=$cli bash "$repo/scripts/slurm_sweep.sh" "$t/sw" 4 00:05:00 1 -- "${plan[@]}" ||
  fail "scripts/slurm_sweep.sh"
for _ in $(seq 180); do
  [ -f "$t/sw/results.csv" ] && [ -z "$(squeue -h 2> /dev/null)" ] && break
  sleep 1
done
[ -f "$t/sw/results.csv" ] || fail "no merged results.csv after 180 s (squeue: $(squeue -h))"
"$cli" sweep "${plan[@]}" --quiet --out "$t/local" > /dev/null
cmp "$t/sw/results.csv" "$t/local/results.csv" || fail "merged results.csv differs from a local run's"
echo "slurm test: 4 array tasks + merge (afterok): merged results.csv ($(($(wc -l < "$t/sw/results.csv") - 1)) runs) equals the local sweep's"
