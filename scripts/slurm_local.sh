#!/usr/bin/env bash
# scripts/slurm_local.sh [COMMAND ARGS...] — a one-node Slurm cluster on this machine, for as long
# as COMMAND runs: munged, slurmctld and slurmd on 127.0.0.1 with a generated minimal slurm.conf
# (one node with this machine's cores and memory; process tracking by /proc, no cgroups, no
# accounting database, no systemd), everything (config, state, spool, logs, munge key and socket)
# in a fresh temporary folder. It waits (bounded) until the node is idle, runs COMMAND with
# SLURM_CONF exported (sbatch, squeue, scancel, scontrol, srun talk to this cluster and no other),
# and on exit, whatever happens (COMMAND's end, an error, INT or TERM), cancels the cluster's jobs
# and stops exactly the processes it started (bounded waits, then SIGKILL), then removes the folder.
#
#   scripts/slurm_local.sh                  an interactive shell on the cluster (exit it to stop)
#   scripts/slurm_local.sh sbatch --wrap hostname   ... any command; its exit code is returned
#
# Needs root (slurmd starts job steps as the submitting user) and the Debian packages slurm-wlm
# and munge (scripts/deps.sh lists them for the test job). Exit codes besides COMMAND's: 77 Slurm
# cannot be tried here (not installed, not root), 78 the daemons did not come up (their log tails
# on stderr). Environment: MMS_SLURM_START_S (60) bounds the start, MMS_SLURM_KEEP=1 keeps the
# folder (logs) after the stop, MMS_SLURM_CPUS (nproc) the node's CPUs.
# shellcheck disable=SC2317 # (the teardown's functions run from the EXIT trap, which shellcheck does not follow)
set -u
say() { echo "slurm_local.sh: $*" >&2; }

# --- Can it run here at all?
for p in munged mungekey slurmctld slurmd sbatch squeue scancel scontrol sinfo; do
  command -v "$p" >/dev/null 2>&1 ||
    { say "skipped: $p not found (Debian: apt-get install slurm-wlm munge, or scripts/deps.sh)"; exit 77; }
done
[ "$(id -u)" -eq 0 ] || { say "skipped: slurmd must run as root to start job steps"; exit 77; }

start_s=${MMS_SLURM_START_S:-60}
cpus=${MMS_SLURM_CPUS:-$(nproc)}
# /tmp, not a deep build folder: the munge socket path must fit a sockaddr_un (108 bytes).
dir=$(mktemp -d /tmp/mms-slurm.XXXXXX) || { say "cannot make a temporary folder"; exit 78; }
# munged wants its socket folder traversable by all and writable by its owner only.
chmod 755 "$dir"
mkdir -p "$dir/munge" "$dir/state" "$dir/spool" "$dir/log"
chmod 700 "$dir/state" "$dir/spool"
pids=()         # what this script started, in start order: munged slurmctld slurmd
cmd_pid=""

# The processes other than the daemons holding a file of the folder open: the job steps
# (slurmstepd) of this cluster's slurmd and slurmctld's helper log into it. Nothing else on the
# machine has these files, so this finds ours only.
holders() {
  find /proc/[0-9]*/fd -lname "$dir/*" 2>/dev/null | cut -d/ -f3 | sort -u |
    while read -r p; do [[ " $$ ${pids[*]} " == *" $p "* ]] || echo "$p"; done
}
# wait_gone SECONDS PID...: true once none of the PIDs is alive, false at the deadline.
wait_gone() {
  local deadline=$(($(date +%s) + $1)) p alive
  shift
  while :; do
    alive=0
    for p in "$@"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" -eq 0 ] && return 0
    [ "$(date +%s)" -ge "$deadline" ] && return 1
    sleep 0.2
  done
}
stop() { # TERM, then KILL after SECONDS: stop SECONDS [PID...]
  local s=$1 p
  shift
  [ $# -eq 0 ] && return 0
  kill -TERM "$@" 2>/dev/null
  wait_gone "$s" "$@" && return 0
  for p in "$@"; do kill -0 "$p" 2>/dev/null && say "pid $p did not stop in ${s} s: SIGKILL"; done
  kill -KILL "$@" 2>/dev/null
  wait_gone 5 "$@"
}
teardown() {
  local rc=$? i left
  trap - EXIT INT TERM HUP
  trap '' PIPE  # (say may write to a closed pipe now)
  [ -n "$cmd_pid" ] && stop 10 "$cmd_pid"
  if [ ${#pids[@]} -ge 3 ]; then
    # The cluster's jobs first, so their steps end under slurmd's control (KillWait below).
    if kill -0 "${pids[1]}" 2>/dev/null; then
      scancel --quiet --partition=mms 2>/dev/null
      i=$((SECONDS + 15))
      while [ "$SECONDS" -lt "$i" ] && [ -n "$(squeue -h -o %i 2>/dev/null)" ]; do sleep 0.2; done
    fi
    # slurmctld while slurmd still answers (it stops its helper slurmscriptd itself), then slurmd.
    stop 10 "${pids[1]}"
    stop 10 "${pids[2]}"
  fi
  mapfile -t left < <(holders)
  [ ${#left[@]} -gt 0 ] && { say "stopping leftover cluster processes ${left[*]}"; stop 5 "${left[@]}"; }
  # munged last: the daemons authenticate through it until the end.
  [ ${#pids[@]} -ge 1 ] && stop 10 "${pids[0]}"
  if [ -n "${MMS_SLURM_KEEP:-}" ]; then say "kept $dir (logs in $dir/log)"; else rm -rf "$dir"; fi
  exit "$rc"
}
trap teardown EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
trap 'exit 129' HUP
trap 'exit 141' PIPE

# start_failed WHAT: the daemons did not come up; show why, stop what started (teardown).
start_failed() {
  local f
  say "$1"
  for f in "$dir"/log/*; do [ -s "$f" ] && { echo "--- ${f#"$dir"/} (last lines)" >&2; tail -n 15 "$f" >&2; }; done
  exit 78
}
alive_or_fail() { # NAME PID: the daemon must still run
  kill -0 "$2" 2>/dev/null || start_failed "$1 exited during the start (see its log below)"
}
# A TCP port nothing on the loopback answers on (the daemons bind it next; a clash shows in their log).
free_port() {
  local p
  for _ in $(seq 50); do
    p=$((20000 + RANDOM % 40000))
    (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null || { echo "$p"; return 0; }
  done
  return 1
}

# --- munge: its own key and socket, in the folder.
mungekey --create --keyfile="$dir/munge/munge.key" >"$dir/log/mungekey.log" 2>&1 ||
  start_failed "mungekey could not create a key"
socket=$dir/munge/munge.socket
munged --foreground --key-file="$dir/munge/munge.key" --socket="$socket" \
  --pid-file="$dir/munge/munged.pid" --seed-file="$dir/munge/munged.seed" \
  --log-file="$dir/log/munged.log" >"$dir/log/munged.stderr" 2>&1 &
pids+=($!)
deadline=$((SECONDS + start_s))  # (by the clock: a slow answer counts against the bound too)
while [ "$SECONDS" -lt "$deadline" ]; do
  [ -S "$socket" ] && break
  alive_or_fail munged "${pids[0]}"
  sleep 0.2
done
[ -S "$socket" ] || start_failed "munged made no socket in ${start_s} s"

# --- slurm.conf: one node, one partition, nothing that needs cgroups, systemd or a database.
host=$(hostname -s 2>/dev/null || hostname)
mem=$(slurmd -C 2>/dev/null | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
ctld_port=$(free_port) && slurmd_port=$(free_port) && [ "$ctld_port" != "$slurmd_port" ] ||
  start_failed "no two free TCP ports found"
cat >"$dir/slurm.conf" <<EOF
# Generated by scripts/slurm_local.sh: a one-node cluster on 127.0.0.1 in $dir.
ClusterName=mms-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
# No cgroups in a container: processes tracked through /proc, tasks not bound.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
# One task per core (several array tasks share the node), memory not a consumable.
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
ReturnToService=2
SlurmdParameters=config_overrides
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=${mem:-1000} State=UNKNOWN
PartitionName=mms Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
# Only this cluster: no setting of an enclosing Slurm job (ctest run inside an allocation) leaks in.
# shellcheck disable=SC2046
unset $(compgen -e | grep -E '^(SLURM|SBATCH|SRUN|SALLOC|SQUEUE|SINFO|SCANCEL)_')
export SLURM_CONF=$dir/slurm.conf
slurmctld -D -f "$SLURM_CONF" >"$dir/log/slurmctld.stderr" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$dir/log/slurmd.stderr" 2>&1 &
pids+=($!)

# --- Ready when the node is idle (registered, no job).
state=""
deadline=$((SECONDS + start_s))
while [ "$SECONDS" -lt "$deadline" ]; do
  alive_or_fail slurmctld "${pids[1]}"
  alive_or_fail slurmd "${pids[2]}"
  state=$(sinfo -h -n "$host" -o %t 2>/dev/null)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || start_failed "node $host not idle after ${start_s} s (state '${state:-no answer}')"
say "cluster up: node $host ($cpus CPUs), partition mms; SLURM_CONF=$SLURM_CONF"

if [ $# -eq 0 ]; then
  # By hand: a shell on the cluster (in the foreground, so it owns the terminal and its Ctrl-C).
  say "a shell with SLURM_CONF set (sinfo, sbatch, squeue, ...); exit it to stop the cluster"
  "${SHELL:-bash}" -i
  exit $?
fi
# COMMAND in the background and waited for, so INT/TERM reach the trap at once.
"$@" &
cmd_pid=$!
wait "$cmd_pid"
rc=$?
cmd_pid=""
exit "$rc"
