#!/usr/bin/env bash
# The Slurm example on a real one-node cluster: installs slurm-wlm and munge from Debian if
# missing, starts munged (if it is not running), slurmctld and slurmd on localhost with a config
# of its own (the system's /etc/slurm is left alone), submits examples/slurm/ over objects/ as a
# 4-task array plus the merge, waits (with a timeout), compares the merged tables with a
# single-machine run, and stops the daemons it started. Needs root (or passwordless sudo
# for apt-get and the daemons' users); takes about a minute after the install.
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$(pwd)
timeout_s=${SLURM_TEST_TIMEOUT:-240}

if [ "$(id -u)" -ne 0 ]; then
    echo "tests/slurm/run.sh: needs root to run slurmctld, slurmd and munged" >&2
    exit 1
fi
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    echo "installing slurm-wlm and munge" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null
    apt-get install -y -qq slurm-wlm munge >/dev/null
fi

cargo build --release --quiet
cutsim=$repo/target/release/cutsim

work=$(mktemp -d /tmp/cutsim-slurm.XXXXXX)
mkdir -p "$work/state" "$work/spool" "$work/log" "$work/results"
started_munged=""
cleanup() {
    status=$?
    pids=""
    for pidfile in "$work/slurmd.pid" "$work/ctld.pid"; do
        [ -s "$pidfile" ] && pids="$pids $(cat "$pidfile")"
    done
    [ -n "$started_munged" ] && pids="$pids $started_munged"
    for pid in $pids; do kill "$pid" 2>/dev/null || true; done
    # slurmctld saves its state as it stops: wait for the daemons before removing their folder.
    for _ in $(seq 50); do
        alive=""
        for pid in $pids; do kill -0 "$pid" 2>/dev/null && alive=1; done
        [ -z "$alive" ] && break
        sleep 0.2
    done
    if [ "$status" -ne 0 ]; then
        echo "slurm test failed; logs:" >&2
        tail -n 20 "$work"/log/*.log "$work"/results/*.out 2>/dev/null >&2 || true
    fi
    rm -rf "$work" 2>/dev/null || { sleep 1; rm -rf "$work" || true; }
    exit "$status"
}
trap cleanup EXIT

# munge: a key if there is none, and the daemon if it is not answering.
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    mkdir -p /etc/munge /var/log/munge /run/munge /var/lib/munge
    if [ ! -s /etc/munge/munge.key ]; then
        dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
    fi
    chown -R munge:munge /etc/munge /var/log/munge /run/munge /var/lib/munge
    chmod 0400 /etc/munge/munge.key
    su -s /bin/sh munge -c /usr/sbin/munged
    for _ in $(seq 50); do [ -s /run/munge/munged.pid ] && break; sleep 0.1; done
    started_munged=$(cat /run/munge/munged.pid)
    munge -n | unmunge >/dev/null
fi

host=$(hostname -s)
cpus=$(nproc)
memory=$(( $(free -m | awk '/^Mem:/ {print $2}') * 9 / 10 ))
export SLURM_CONF=$work/slurm.conf
cat > "$SLURM_CONF" <<CONF
ClusterName=cutsimtest
SlurmctldHost=$host
SlurmUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldLogFile=$work/log/ctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmctldPidFile=$work/ctld.pid
SlurmdPidFile=$work/slurmd.pid
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
MailProg=/bin/true
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
deadline=$((SECONDS + 60))
until sinfo -h -o '%t' 2>/dev/null | grep -qE '^idle'; do
    [ $SECONDS -lt $deadline ] || { echo "the node did not become idle" >&2; sinfo >&2 || true; exit 1; }
    sleep 0.5
done
echo "[${SECONDS}s] one-node cluster up" >&2

# The batch: 4 shards of objects/ with the robot, then the merge.
export CUTSIM=$cutsim INPUTS=objects RESULTS=$work/results
ids=$(sbatch --parsable --chdir="$repo" --output="$work/results/eval-%a.out" --array=0-3 \
    examples/slurm/eval-array.sbatch)
merge=$(sbatch --parsable --chdir="$repo" --output="$work/results/merge.out" --dependency="afterok:$ids" \
    examples/slurm/merge.sbatch)
echo "[${SECONDS}s] submitted array $ids and merge $merge" >&2

# Meanwhile, the same batch on this machine.
"$cutsim" eval objects --quiet --out "$work/single"
echo "[${SECONDS}s] single-machine run done" >&2

deadline=$((SECONDS + timeout_s))
while [ -n "$(squeue -h -j "$ids,$merge" 2>/dev/null)" ]; do
    [ $SECONDS -lt $deadline ] || { echo "the jobs did not finish within ${timeout_s}s" >&2; squeue >&2; exit 1; }
    sleep 1
done
echo "[${SECONDS}s] jobs done" >&2
merged=$work/results/merged
[ -s "$merged/metrics.json" ] || { echo "the merge job wrote no metrics.json" >&2; exit 1; }
grep -q '"complete": true' "$merged/metrics.json" || { echo "the merged run is incomplete" >&2; exit 1; }

# The tables must be the single run's, timings (*_ms) aside.
no_timings() { sed -E 's/"[a-z0-9_]+_ms":(null|[-+0-9.eE]+),?//g' "$1"; }
if ! diff <(no_timings "$merged/metrics.jsonl") <(no_timings "$work/single/metrics.jsonl") >&2; then
    echo "the merged rows differ from the single-machine run" >&2
    exit 1
fi
"$cutsim" check "$merged/metrics.json" --thresholds thresholds.toml --baseline "$work/single/metrics.json" \
    --tolerance 0
rows=$(wc -l < "$merged/metrics.jsonl")
echo "slurm: 4 shards + merge = the single run ($rows objects)" >&2
