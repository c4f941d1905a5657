#!/usr/bin/env bash
# A real Slurm cluster of one node on this machine: munged, slurmctld and
# slurmd started here, `mcvar slurm reproduce --submit` run on it, the merged
# output compared with one process's, and the daemons stopped by their PIDs.
# Called by .ci/run as root on Debian (it installs slurm-wlm and munge);
# skipped with a message elsewhere. Usage: tests/slurm/run.sh [path/to/mcvar]
# (`--install`: only install the packages, as .ci/run does while it builds).
set -euo pipefail
cd "$(dirname "$0")/../.."
MCVAR=${1:-target/release/mcvar}
if [ "$(id -u)" != 0 ] || [ ! -f /etc/debian_version ]; then
    echo "tests/slurm/run.sh: skipped (needs root on Debian to install and start Slurm)"
    exit 0
fi
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q slurm-wlm munge >/dev/null 2>&1 \
        || { apt-get update -q >/dev/null && apt-get install -y -q slurm-wlm munge >/dev/null; }
fi
[ "$MCVAR" = --install ] && exit 0
MCVAR=$(realpath "$MCVAR")
T=$(mktemp -d /tmp/mcvar-slurm.XXXXXX)
chmod 755 "$T"
PIDS=()
cleanup() {
    local all=("${PIDS[@]}")
    for f in "$T"/slurmctld.pid "$T"/slurmd.pid "$T/munge/munged.pid"; do
        [ -f "$f" ] && all+=("$(cat "$f")")
    done
    for p in "${all[@]}"; do kill "$p" 2>/dev/null || true; done
    # The daemons write their state as they stop: wait for them (up to 10 s)
    # before removing the folder they write into.
    for _ in $(seq 50); do
        local alive=0
        for p in "${all[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
        [ $alive = 0 ] && break
        sleep 0.2
    done
    if [ -z "${KEEP:-}" ]; then rm -rf "$T" 2>/dev/null || { sleep 1; rm -rf "$T" || true; }; fi
    return 0
}
trap cleanup EXIT
KEEP=1

# munge: a 1024-byte key owned by munge, its own socket and pid file.
mkdir -p /etc/munge /run/munge "$T/munge"
if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
chown munge:munge /etc/munge/munge.key /run/munge "$T/munge"
chmod 400 /etc/munge/munge.key
runuser -u munge -- munged --socket=/run/munge/munge.socket.2 \
    --pid-file="$T/munge/munged.pid" --log-file="$T/munge/munged.log" --seed-file="$T/munge/seed" --force
for _ in $(seq 50); do [ -f "$T/munge/munged.pid" ] && break; sleep 0.1; done
[ -f "$T/munge/munged.pid" ] || { echo "munged did not start"; cat "$T/munge/munged.log"; exit 1; }

HOST=$(hostname -s)
CPUS=$(nproc)
MEM=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
mkdir -p "$T/state" "$T/spool"
cat > "$T/slurm.conf" <<CONF
ClusterName=mcvar
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
NodeName=$HOST CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
cat > "$T/cgroup.conf" <<CONF
CgroupPlugin=cgroup/v1
IgnoreSystemd=yes
CONF
export SLURM_CONF="$T/slurm.conf"
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 100); do
    sinfo -h -o %t 2>/dev/null | grep -qE '^idle' && break
    sleep 0.2
done
sinfo -h -o '%P %t %c' || { cat "$T"/slurmctld.log "$T"/slurmd.log; exit 1; }

OUT=$T/out
ONE=$T/one
start=$(date +%s)
"$MCVAR" slurm reproduce --quick --only white,jittered --tasks 3 --cpus-per-task 1 \
    --out-dir "$OUT" --submit | tee "$T/submit.txt"
MERGE=$(sed -n 's/.*merge as job \([0-9]*\).*/\1/p' "$T/submit.txt")
ARRAY=$(sed -n 's/.*array as job \([0-9]*\).*/\1/p' "$T/submit.txt")
for _ in $(seq 1200); do
    [ -z "$(squeue -h -j "$ARRAY,$MERGE" 2>/dev/null)" ] && break
    sleep 0.5
done
if [ -n "$(squeue -h -j "$ARRAY,$MERGE" 2>/dev/null)" ]; then
    echo "tests/slurm/run.sh: jobs still queued after 10 minutes"; squeue; exit 1
fi
echo "array and merge finished in $(( $(date +%s) - start )) s"
[ -f "$OUT/report.md" ] || { echo "no report: the merge did not run"; cat "$OUT"/slurm/*.log; exit 1; }
ls "$OUT/shards"
MCVAR_CACHE_DIR=$T/cache "$MCVAR" reproduce --quick --only white,jittered --quiet --out-dir "$ONE" >/dev/null
# Every file byte for byte, but the Cornell rows' render times in summary.json
# (wall-clock seconds, read back from the shards' cells by the merge).
status=0
for f in "$ONE"/*; do
    name=$(basename "$f")
    [ -f "$f" ] || continue
    if [ "$name" = summary.json ]; then
        cmp -s <(grep -v '"seconds"' "$f") <(grep -v '"seconds"' "$OUT/$name") \
            || { echo "DIFF $name"; status=1; }
    else
        cmp -s "$f" "$OUT/$name" || { echo "DIFF $name"; status=1; }
    fi
done
if [ $status = 0 ]; then
    echo "tests/slurm/run.sh: the Slurm run equals one process's output"
    KEEP=
else
    echo "logs kept in $T"
fi
exit $status
