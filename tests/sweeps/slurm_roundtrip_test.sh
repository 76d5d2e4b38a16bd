#!/usr/bin/env bash
# The Slurm round trip of docs/sweeps.md on a real single-node cluster that this test starts itself:
# munged, slurmctld and slurmd (Debian's munge and slurm-wlm, no systemd) with a key and a slurm.conf in a
# temporary folder. A 4-shard sweep of tests/sweeps/tiny.yaml (2 DVL noise grades x 2 seeds) is planned
# twice; one copy runs locally (`seatwin sweep run --jobs 2`), the other is submitted as an sbatch array
# (`seatwin sweep submit`), waited on with squeue and checked with scontrol (sacct needs slurmdbd, which a
# test cluster does not have); both are collected and their sweep.csv, sweep.json, shards.csv and every
# shard's metrics.json must be byte-identical. The cluster is shut down on every exit path.
#
# Usage: slurm_roundtrip_test.sh SEATWIN TINY_SCENARIO WORK_DIR
# Exit 0 pass, 1 fail, 77 skip (Slurm or munge missing) -- a skip is a failure under SEATWIN_REQUIRE_SLURM=1.
set -euo pipefail
seatwin=$1
tiny=$2
work=$3

skip() {
  if [[ "${SEATWIN_REQUIRE_SLURM:-0}" == "1" ]]; then
    echo "FAIL: $* (SEATWIN_REQUIRE_SLURM=1: a skip is a failure; tools/install-deps.sh installs slurm-wlm munge)"
    exit 1
  fi
  echo "SKIP: $*"
  exit 77
}
for tool in munged mungekey slurmctld slurmd sbatch squeue scontrol; do
  command -v "$tool" > /dev/null || skip "'$tool' not found (apt-get install slurm-wlm munge)"
done

rm -rf "$work"
mkdir -p "$work"
# the cluster's state lives in a short /tmp path (a unix socket path is limited to 108 bytes)
cluster=$(mktemp -d /tmp/seatwin-slurm.XXXXXX)
chmod 755 "$cluster"
mkdir -p "$cluster/munge" "$cluster/ctld" "$cluster/d" "$cluster/log"
chmod 700 "$cluster/munge"
export SLURM_CONF=$cluster/slurm.conf

cleanup() {
  set +e
  scontrol shutdown > /dev/null 2>&1
  for pidfile in "$cluster/slurmctld.pid" "$cluster/slurmd.pid"; do
    for _ in $(seq 50); do
      [[ -f "$pidfile" ]] && kill -0 "$(cat "$pidfile")" 2> /dev/null || break
      sleep 0.1
    done
    [[ -f "$pidfile" ]] && kill "$(cat "$pidfile")" 2> /dev/null
  done
  munged --stop --socket="$cluster/munge/munge.sock" > /dev/null 2>&1
  rm -rf "$cluster"
}
trap cleanup EXIT

fail() {
  echo "FAIL: $*"
  for f in "$cluster"/log/*.log; do
    echo "---- $f"
    tail -20 "$f"
  done
  exit 1
}

# munge: a fresh key, our own socket
mungekey -c -k "$cluster/munge/munge.key" > /dev/null
chmod 400 "$cluster/munge/munge.key"
munged --force --key-file="$cluster/munge/munge.key" --socket="$cluster/munge/munge.sock" \
  --pid-file="$cluster/munge/munged.pid" --seed-file="$cluster/munge/seed" --log-file="$cluster/log/munged.log" ||
  fail "munged did not start"

host=$(hostname -s)
port=$((20000 + RANDOM % 20000))
user=$(id -un)
cat > "$SLURM_CONF" << EOF
ClusterName=seatwin-test
SlurmctldHost=$host
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$cluster/munge/munge.sock
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmctldPidFile=$cluster/slurmctld.pid
SlurmdPidFile=$cluster/slurmd.pid
StateSaveLocation=$cluster/ctld
SlurmdSpoolDir=$cluster/d
SlurmctldLogFile=$cluster/log/slurmctld.log
SlurmdLogFile=$cluster/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
MinJobAge=600
NodeName=$host CPUs=2 State=UNKNOWN
PartitionName=seatwin Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
for _ in $(seq 100); do
  sinfo -h -o %T 2> /dev/null | grep -q idle && break
  sleep 0.2
done
sinfo -h -o %T | grep -q idle || fail "the node did not come up idle: $(sinfo 2>&1)"

# the same sweep planned twice
cat > "$work/sweep.yaml" << EOF
base: $tiny
seeds: {from: 1, count: 2}
axes:
  sensors.dvl.velocity_sigma_mps: [0.002, 0.01]
EOF
"$seatwin" sweep plan "$work/sweep.yaml" --out "$work/local" --no-report > /dev/null || fail "plan"
"$seatwin" sweep plan "$work/sweep.yaml" --out "$work/slurm" --no-report > /dev/null || fail "plan"

# submit first (the cluster runs while the local copy runs)
submitted=$("$seatwin" sweep submit "$work/slurm" --partition seatwin --array-parallel 2) || fail "submit: $submitted"
job=$(sed -n 's/^submitted job \([0-9][0-9]*\)$/\1/p' <<< "$submitted")
[[ -n "$job" ]] || fail "no job id in: $submitted"
grep -q -- "--array=0-3%2" "$work/slurm/slurm/sweep.sbatch" || fail "the script is not a 4-task array"
"$seatwin" sweep run "$work/local" --jobs 2 > "$work/local.out" || fail "local run: $(cat "$work/local.out")"

for _ in $(seq 600); do
  [[ -z "$(squeue -h -j "$job" 2> /dev/null)" ]] && break
  sleep 1
done
[[ -z "$(squeue -h -j "$job")" ]] && echo "job $job left the queue" || fail "job $job still queued after 600 s"
states=$(scontrol show job "$job" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | sort | uniq -c)
echo "array task states: $states"
[[ $(scontrol show job "$job" | grep -c "JobState=COMPLETED") == 4 ]] || fail "not 4 COMPLETED tasks: $states"

"$seatwin" sweep collect "$work/local" --no-report > /dev/null || fail "collect local"
"$seatwin" sweep collect "$work/slurm" --no-report > /dev/null || fail "collect slurm"
for f in sweep.csv sweep.json shards.csv runs/shard-000{0,1,2,3}/metrics.json; do
  cmp "$work/local/$f" "$work/slurm/$f" || fail "$f differs between the local and the Slurm run"
done
[[ $(grep -c "^,,dr.ate_rmse_m,4," "$work/slurm/sweep.csv") == 1 ]] || fail "sweep.csv lacks the 4-shard rows"
echo "PASS: 4 shards on Slurm (job $job) byte-identical to the local run"
