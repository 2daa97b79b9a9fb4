#!/bin/bash
# A real single-node Slurm (munged + slurmctld + slurmd from Debian's slurm-wlm and
# munge), started by this script with its own key, socket, ports, config and state
# folders under one temporary folder, so it needs nothing running beforehand and does not
# clash with another run of itself (a concurrent ctest) or with a system Slurm. It submits
# `facefarm submit render|batch|sweep … --slurm --chunks N` at once, waits, and checks
# that every frame of every shot was rendered exactly once and that each dependent job
# wrote its videos, contact sheet, plots and report. Daemons are stopped by their
# recorded pids at exit (and by a watchdog if this script is killed).
#
# Usage: slurm_array_test.sh FACEFARM_BINARY TEST_DATA_DIR
# Exit: 0 pass, 1 fail, 77 skip (only when Slurm cannot be started here: not root and no
# passwordless sudo, or slurm-wlm/munge neither installed nor installable).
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
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >/dev/null 2>&1 ||
    { DEBIAN_FRONTEND=noninteractive apt-get update -q >/dev/null 2>&1 &&
      DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >/dev/null 2>&1; } ||
    { echo "SKIP: slurm-wlm and munge are not installed and apt-get could not install them"; exit 77; }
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
    tail -n 20 "$T"/log/* "$T"/out/tiny/slurm/*.log "$T"/batch/tiny/slurm/*.log "$T"/sweep/tiny/slurm/*.log 2>/dev/null || true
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

# Three submissions at once, each in its own output folder (the tiny scene: 32x32, 2 spp,
# 5 frames a shot): render in 3 array tasks, a batch of two emotions and a 2-point
# sweep in 2 tasks each; each with its dependent finishing job.
cd "$T"
SUBMITTED=()
submit() {  # submit NAME facefarm-submit-arguments...; sets ${NAME}_ARRAY and ${NAME}_FINISH
  local name=$1; shift
  "$FACEFARM" submit "$@" >"$T/$name.submit.out"
  cat "$T/$name.submit.out"
  local a f
  a=$(sed -n 's/^submitted array job \([0-9]*\) .*finishing job \([0-9]*\).*/\1/p' "$T/$name.submit.out")
  f=$(sed -n 's/^submitted array job \([0-9]*\) .*finishing job \([0-9]*\).*/\2/p' "$T/$name.submit.out")
  [ -n "$a" ] && [ -n "$f" ] || { echo "FAIL: no job ids in the output of submit $name"; exit 1; }
  scontrol show job "$f" | grep -q "Dependency=afterok:${a}" ||
    { echo "FAIL: the finishing job of $name does not depend on array $a"; scontrol show job "$f"; exit 1; }
  printf -v "${name}_ARRAY" %s "$a"
  printf -v "${name}_FINISH" %s "$f"
  SUBMITTED+=("$a" "$f")
}
COMMON=(--slurm --cpus-per-task 1 --time 10:00)
submit render render "$DATA/tiny.toml" "${COMMON[@]}" --chunks 3 --out "$T/out" --no-trajectories
submit batch batch "$DATA/tiny.toml" "${COMMON[@]}" --chunks 2 --out "$T/batch" --emotions joy,fear
submit sweep sweep "$DATA/tiny.toml" "${COMMON[@]}" --chunks 2 --out "$T/sweep" \
  --vary 'animation.timeline[0].alpha=0.5,1' --bones jaw

ids=$(IFS=,; echo "${SUBMITTED[*]}")
for _ in $(seq 720); do
  [ -z "$(squeue -h -j "$ids" 2>/dev/null)" ] && break
  sleep 0.5
done
[ -z "$(squeue -h -j "$ids" 2>/dev/null)" ] || { echo "FAIL: jobs still queued after 360 s"; squeue; exit 1; }

fail=0
# "frame N (i/n) done in" lines of task logs as "<shot>:<N>" words, in order; a batch or
# sweep task names each shot first ("batch: shot 1/2 joy").
frames_done() {
  awk '/^(batch|sweep): shot [0-9]+\/[0-9]+ /{shot=$4}
       /^frame [0-9]+ \([0-9]+\/[0-9]+\) done in /{print (shot == "" ? "" : shot ":") $2}' "$@" | sort | tr '\n' ' '
}
ffprobe_frames() {
  ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$1" 2>/dev/null
}
# The finishing job ran (its log exists) and wrote every file it should.
check_finish() {  # check_finish NAME JOB_DIR FILE...
  local name=$1 dir=$2; shift 2
  local finish_var="${name}_FINISH"
  [ -s "$dir/slurm/$name-finish-${!finish_var}.log" ] || { echo "FAIL: the finishing job of $name left no log"; fail=1; }
  for f in "$@"; do
    [ -s "$dir/$f" ] || { echo "FAIL: $name: the finishing job did not write $dir/$f"; fail=1; continue; }
    case "$f" in
      *.mp4) n=$(ffprobe_frames "$dir/$f"); [ "$n" = 5 ] || { echo "FAIL: $dir/$f has '$n' frames, expected 5"; fail=1; } ;;
    esac
  done
  "$FACEFARM" status "$dir" >"$T/$name.status" || { echo "FAIL: facefarm status says $name is incomplete"; cat "$T/$name.status"; fail=1; }
}
# The report shows the videos it links to and every shot's 5 frames done.
check_report() {  # check_report NAME JOB_DIR SHOTS MP4...
  local name=$1 dir=$2 shots=$3; shift 3
  local done_cells
  done_cells=$(grep -o '<td class="ok">5 / 5</td>' "$dir/index.html" | wc -l)
  [ "$done_cells" = "$shots" ] || { echo "FAIL: $name report: $done_cells shots with '5 / 5' frames done, expected $shots"; fail=1; }
  for v in "$@"; do
    grep -q "<video [^>]*src=\"$v\"" "$dir/index.html" || { echo "FAIL: $name report has no <video> of $v"; fail=1; }
  done
}

# render: every frame exactly once over the 3 tasks; the manifest agrees (3 pids).
SHOT="$T/out/tiny"
logs=$(ls "$SHOT"/slurm/render-"${render_ARRAY}"_*.log | wc -l)
[ "$logs" = 3 ] || { echo "FAIL: expected 3 render task logs, found $logs"; fail=1; }
rendered=$(frames_done "$SHOT"/slurm/render-"${render_ARRAY}"_*.log)
[ "$rendered" = "0 1 2 3 4 " ] || { echo "FAIL: frames rendered by the render tasks: '$rendered' (expected each of 0-4 once)"; fail=1; }
python3 - "$SHOT/manifest.json" <<'PY' || fail=1
import json, sys
m = json.load(open(sys.argv[1]))
frames = m["frames"]
ok = sorted(map(int, frames)) == [0, 1, 2, 3, 4] and all(f["status"] == "done" for f in frames.values())
pids = {f["pid"] for f in frames.values()}
if not ok or len(pids) != 3:
    print("FAIL: manifest frames", frames); sys.exit(1)
PY
check_finish render "$SHOT" tiny.mp4 index.html
check_report render "$SHOT" 1 tiny.mp4

# batch: each emotion's frames exactly once over the 2 tasks; videos, plots, sheet, grid, report.
JOB="$T/batch/tiny"
rendered=$(frames_done "$JOB"/slurm/batch-"${batch_ARRAY}"_*.log)
expected=$(for s in fear joy; do for f in 0 1 2 3 4; do echo "$s:$f"; done; done | sort | tr '\n' ' ')
[ "$rendered" = "$expected" ] || { echo "FAIL: batch frames rendered: '$rendered' (expected '$expected')"; fail=1; }
check_finish batch "$JOB" joy/joy.mp4 fear/fear.mp4 joy/trajectory.png fear/trajectory.png contact_sheet.png grid.mp4 index.html
check_report batch "$JOB" 2 joy/joy.mp4 fear/fear.mp4 grid.mp4

# sweep: each point's frames exactly once; videos, labelled sheet, grid, overlay plot, report.
JOB="$T/sweep/tiny"
rendered=$(frames_done "$JOB"/slurm/sweep-"${sweep_ARRAY}"_*.log)
expected=$(for s in alpha-0.5 alpha-1; do for f in 0 1 2 3 4; do echo "$s:$f"; done; done | sort | tr '\n' ' ')
[ "$rendered" = "$expected" ] || { echo "FAIL: sweep frames rendered: '$rendered' (expected '$expected')"; fail=1; }
check_finish sweep "$JOB" alpha-0.5/alpha-0.5.mp4 alpha-1/alpha-1.mp4 contact_sheet.png grid.mp4 trajectories_overlay.png index.html
check_report sweep "$JOB" 2 alpha-0.5/alpha-0.5.mp4 alpha-1/alpha-1.mp4 grid.mp4

[ "$fail" = 0 ] && echo "PASS: render (3 tasks), batch and sweep (2 tasks each) rendered every frame exactly once; their finishing jobs ran after the arrays and wrote the videos, sheets, plots and reports"
exit "$fail"
