#!/bin/bash
# A real single-node Slurm (munged + slurmctld + slurmd from Debian's slurm-wlm and
# munge), started by this script with its own key, socket, ports, config and state
# folders under one temporary folder, so it needs nothing running beforehand and does not
# clash with another run of itself (a concurrent ctest) or with a system Slurm. It submits
# `facefarm submit render … --slurm --chunks 3`, waits, and checks that every frame was
# rendered exactly once and that the dependent job wrote the video. Daemons are stopped
# by their recorded pids at exit (and by a watchdog if this script is killed).
#
# Usage: slurm_array_test.sh FACEFARM_BINARY TEST_DATA_DIR
# Exit: 0 pass, 1 fail, 77 skip (only when not root and no passwordless sudo).
set -euo pipefail
FACEFARM=$(readlink -f "$1")
DATA=$(readlink -f "$2")

if [ "$(id -u)" != 0 ]; then
  if command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
    exec sudo -n -E "$0" "$@"
  fi
  echo "SKIP: a private Slurm needs root (slurmd runs jobs as their user) and this user is not root and has no passwordless sudo"
  exit 77
fi

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  echo "installing slurm-wlm and munge (apt-get)"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >/dev/null ||
    { DEBIAN_FRONTEND=noninteractive apt-get update -q >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >/dev/null; }
fi

T=$(mktemp -d /tmp/facefarm-slurm.XXXXXX)
chmod 0755 "$T"
PIDS=()
cleanup() {
  local rc=$?
  for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  [ -n "${WATCHDOG:-}" ] && kill "$WATCHDOG" 2>/dev/null || true
  if [ "$rc" != 0 ]; then
    echo "--- logs ($T) ---"
    tail -n 20 "$T"/log/* "$T"/out/tiny/slurm/*.log 2>/dev/null || true
  fi
  [ -z "${FACEFARM_KEEP_SLURM:-}" ] && rm -rf "$T"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 1' INT TERM

# Two free TCP ports for slurmctld and slurmd.
free_port() {
  local p
  while :; do
    p=$(( 20000 + RANDOM % 40000 ))
    ss -Htln "sport = :$p" 2>/dev/null | grep -q . || { echo "$p"; return; }
  done
}
CTLD_PORT=$(free_port)
SLURMD_PORT=$(free_port)
while [ "$SLURMD_PORT" = "$CTLD_PORT" ]; do SLURMD_PORT=$(free_port); done

mkdir -p "$T/munge" "$T/ctld" "$T/slurmd" "$T/log" "$T/out"
chmod 0700 "$T/munge"
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$T/munge/munge.key"
SOCKET="$T/munge/munge.socket"
/usr/sbin/munged -F -f --socket="$SOCKET" --key-file="$T/munge/munge.key" --pid-file="$T/munge/munged.pid" \
  --log-file="$T/log/munged.log" --seed-file="$T/munge/munged.seed" </dev/null >"$T/log/munged.out" 2>&1 &
PIDS+=($!)
for _ in $(seq 100); do [ -S "$SOCKET" ] && break; sleep 0.1; done
munge -n --socket="$SOCKET" | unmunge --socket="$SOCKET" >/dev/null

H=$(hostname -s)
MEM=$(( $(free -m | awk '/^Mem:/{print $2}') / 2 ))
CPUS=$(nproc)
export SLURM_CONF="$T/slurm.conf"
cat >"$SLURM_CONF" <<CONF
ClusterName=ff$$
SlurmctldHost=$H(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCKET
MpiDefault=none
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SlurmctldPidFile=$T/ctld/slurmctld.pid
SlurmdPidFile=$T/slurmd/slurmd.pid
StateSaveLocation=$T/ctld
SlurmdSpoolDir=$T/slurmd
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
NodeName=$H NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF

/usr/sbin/slurmctld -D -f "$SLURM_CONF" </dev/null >"$T/log/slurmctld.out" 2>&1 &
PIDS+=($!)
/usr/sbin/slurmd -D -f "$SLURM_CONF" -N "$H" </dev/null >"$T/log/slurmd.out" 2>&1 &
PIDS+=($!)
# If this script is killed without running its trap, the watchdog stops the daemons.
( while kill -0 $$ 2>/dev/null; do sleep 2; done; kill "${PIDS[@]}" 2>/dev/null ) </dev/null >/dev/null 2>&1 &
WATCHDOG=$!

state=""
for _ in $(seq 240); do
  state=$(sinfo -h -N -o %t 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || { echo "FAIL: the private Slurm node did not become idle (state '$state')"; exit 1; }
echo "private Slurm up: node $H, ports $CTLD_PORT/$SLURMD_PORT, folder $T"

# The job: 5 frames of the tiny scene in 3 array tasks, then the video.
cd "$T"
"$FACEFARM" submit render "$DATA/tiny.toml" --slurm --chunks 3 --cpus-per-task 1 --time 10:00 \
  --out "$T/out" --no-trajectories >"$T/submit.out"
cat "$T/submit.out"
ARRAY_ID=$(sed -n 's/^submitted array job \([0-9]*\) .*finishing job \([0-9]*\).*/\1/p' "$T/submit.out")
FINISH_ID=$(sed -n 's/^submitted array job \([0-9]*\) .*finishing job \([0-9]*\).*/\2/p' "$T/submit.out")
[ -n "$ARRAY_ID" ] && [ -n "$FINISH_ID" ] || { echo "FAIL: no job ids in the submit output"; exit 1; }
scontrol show job "$FINISH_ID" | grep -q "Dependency=afterok:${ARRAY_ID}" ||
  { echo "FAIL: the finishing job does not depend on array $ARRAY_ID"; scontrol show job "$FINISH_ID"; exit 1; }

for _ in $(seq 600); do
  [ -z "$(squeue -h -j "$ARRAY_ID,$FINISH_ID" 2>/dev/null)" ] && break
  sleep 0.5
done
[ -z "$(squeue -h -j "$ARRAY_ID,$FINISH_ID" 2>/dev/null)" ] || { echo "FAIL: jobs still queued after 300 s"; squeue; exit 1; }

SHOT="$T/out/tiny"
fail=0
# Every frame exactly once: the tasks' logs list each frame's "done" line once in all.
logs=$(ls "$SHOT"/slurm/render-"${ARRAY_ID}"_*.log | wc -l)
[ "$logs" = 3 ] || { echo "FAIL: expected 3 task logs, found $logs"; fail=1; }
rendered=$(cat "$SHOT"/slurm/render-"${ARRAY_ID}"_*.log | sed -n 's/^frame \([0-9]*\) ([0-9]*\/[0-9]*) done in .*/\1/p' | sort -n | tr '\n' ' ')
[ "$rendered" = "0 1 2 3 4 " ] || { echo "FAIL: frames rendered by the tasks: '$rendered' (expected each of 0-4 once)"; fail=1; }
for f in 0 1 2 3 4; do
  [ -s "$SHOT/frame.000$f.exr" ] || { echo "FAIL: frame $f missing"; fail=1; }
done
# The manifest agrees: 5 frames done, by 3 different task processes.
python3 - "$SHOT/manifest.json" <<'PY' || fail=1
import json, sys
m = json.load(open(sys.argv[1]))
frames = m["frames"]
ok = sorted(map(int, frames)) == [0, 1, 2, 3, 4] and all(f["status"] == "done" for f in frames.values())
pids = {f["pid"] for f in frames.values()}
if not ok or len(pids) != 3:
    print("FAIL: manifest frames", frames); sys.exit(1)
PY
"$FACEFARM" status "$SHOT" >/dev/null || { echo "FAIL: facefarm status says the shot is incomplete"; fail=1; }
# The dependent job ran after the array and wrote the video.
finish_log=$(ls "$SHOT"/slurm/render-finish-"${FINISH_ID}".log 2>/dev/null || true)
[ -n "$finish_log" ] || { echo "FAIL: the finishing job left no log"; fail=1; }
mp4=$(ls "$SHOT"/*.mp4 2>/dev/null | head -1 || true)
if [ -z "$mp4" ]; then
  echo "FAIL: the finishing job wrote no MP4 in $SHOT"; fail=1
elif command -v ffprobe >/dev/null; then
  n=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$mp4")
  [ "$n" = 5 ] || { echo "FAIL: $mp4 has $n frames, expected 5"; fail=1; }
fi
[ "$fail" = 0 ] && echo "PASS: 3 array tasks rendered frames 0-4 exactly once; job $FINISH_ID ran after $ARRAY_ID and wrote $(basename "${mp4:-none}")"
exit "$fail"
