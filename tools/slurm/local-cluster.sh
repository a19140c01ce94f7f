#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, from Debian's packages, for trying and testing
# tools/slurm/ (tests/slurm/array.sh; CI runs it from .ci/run).
#
#   tools/slurm/local-cluster.sh install   install munge, slurmctld, slurmd, slurm-client if missing
#   tools/slurm/local-cluster.sh start     (install and) start munged, slurmctld and slurmd
#   tools/slurm/local-cluster.sh status    the daemons, the node and the queue; exit 0 if all run
#   tools/slurm/local-cluster.sh stop      cancel the cluster's jobs, stop exactly what start started
#   tools/slurm/local-cluster.sh env       print the export line the client commands need:
#                                            eval "$(tools/slurm/local-cluster.sh env)"
#                                            sbatch ...; squeue; scontrol show job ...
#
# Everything lives in one private folder, $EILC_SLURM_DIR (default /tmp/eilc-slurm-$UID): the
# MUNGE key, socket, seed, pid and log files; slurm.conf; slurmctld's state, slurmd's spool, the
# daemons' pid and log files, the job-completion log. Nothing is written under /etc and no
# system service is started: the client commands find the cluster through SLURM_CONF, the
# daemons through -f, MUNGE through AuthInfo=socket=... (Installing the Debian packages does
# create /etc/munge/munge.key and the munge and slurm users, as the packages always do; this
# cluster uses neither.) The folder's path is kept short because slurmd puts Unix sockets in its
# spool (108 bytes at most per socket path).
#
# The daemons run in the foreground (munged -F, slurmctld -D, slurmd -D), detached with setsid
# and with their output in the folder, so that their pids are known exactly: stop sends SIGTERM
# to those pids only (then SIGKILL after 10 s), after cancelling the cluster's jobs, and checks
# that nothing started by this cluster is left (job step daemons are found by the SLURM_CONF in
# their environment).
#
# As root the daemons run as root (SlurmUser=SlurmdUser=root); as another user they run as that
# user, which is enough for a single-user cluster (jobs run as the daemons' user).
set -euo pipefail

dir=${EILC_SLURM_DIR:-/tmp/eilc-slurm-$(id -u)}
pkgs=(munge slurmctld slurmd slurm-client)
prog=tools/slurm/local-cluster.sh

die() { echo "$prog: $*" >&2; exit 1; }

# ---- packages (the same way as tools/deps.sh: try first, refresh the lists only if needed) ----
install_packages() {
  local missing=() p
  for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  command -v apt-get >/dev/null 2>&1 || die "apt-get not found; install these by hand: ${missing[*]}"
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null 2>&1 || die "not root and no sudo: install these by hand: ${missing[*]}"
    sudo=(sudo -n)
  fi
  echo "$prog: installing ${missing[*]}" >&2
  local log=${TMPDIR:-/tmp}/eilc-apt-slurm.log
  # Debian's maintainer scripts start the packaged services when they can (with systemd and
  # no policy-rc.d); those use /etc/slurm/slurm.conf, which does not exist, and fail harmlessly.
  # This cluster's ports are not the packaged defaults (6817/6818), so nothing collides.
  if ! "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive \
       apt-get install -y -q --no-install-recommends "${missing[@]}" >"$log" 2>&1; then
    "${sudo[@]}" apt-get update -q >>"$log" 2>&1 || true
    if ! "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive \
         apt-get install -y -q --no-install-recommends "${missing[@]}" >>"$log" 2>&1; then
      tail -20 "$log" >&2
      die "apt-get install failed (log: $log)"
    fi
  fi
}

# ---- pid files: a pid counts as ours only if it is alive (not a zombie) and runs the binary ----
# the state letter of a process (R, S, Z, ...) and its parent, from /proc/PID/stat (the command
# name in parentheses may contain spaces)
proc_state() { sed 's/^.*) //' "/proc/$1/stat" 2>/dev/null | cut -d' ' -f1; }
proc_ppid() { sed 's/^.*) //' "/proc/$1/stat" 2>/dev/null | cut -d' ' -f2; }
alive() { # alive PID NAME
  local pid=$1 name=$2 state exe want
  [ -n "$pid" ] || return 1
  state=$(proc_state "$pid")
  # zombies keep their pid until reaped (the init of a container may never reap them)
  [ -n "$state" ] && [ "$state" != Z ] || return 1
  exe=$(readlink "/proc/$pid/exe" 2>/dev/null) || return 1
  # Debian installs the Slurm daemons as alternatives: slurmctld -> slurmctld-wlm
  want=$(readlink -f "$(command -v "$name" 2>/dev/null || echo "/nonexistent/$name")")
  [ "$exe" = "$want" ]
}
pid_of() { cat "$dir/run/$1.pid" 2>/dev/null || true; }

# ---- ports: the first two free TCP ports from $EILC_SLURM_PORT (default 16817) on -----------
# (from /proc/net/tcp*, state 0A = LISTEN, local port in hex: no dependency on iproute2's ss)
port_free() {
  ! awk -v p="$(printf '%04X' "$1")" '$4 == "0A" && substr($2, length($2) - 3) == p {f = 1} END {exit !f}' \
    /proc/net/tcp /proc/net/tcp6 2>/dev/null
}
pick_ports() {
  local p=${EILC_SLURM_PORT:-16817} found=()
  while [ ${#found[@]} -lt 2 ] && [ "$p" -lt 65000 ]; do
    port_free "$p" && found+=("$p")
    p=$((p + 1))
  done
  [ ${#found[@]} -eq 2 ] || die "no free TCP ports found from ${EILC_SLURM_PORT:-16817}"
  echo "${found[0]} ${found[1]}"
}

write_conf() {
  local host=$1 ctld_port=$2 d_port=$3 node user
  # the node as slurmd itself sees it (CPUs, sockets, cores, threads, RealMemory in MB), so
  # that it registers as configured instead of being drained for a mismatch
  node=$(slurmd -C | head -1) || die "slurmd -C failed"
  case $node in NodeName=*) ;; *) die "unexpected output of slurmd -C: $node" ;; esac
  node=${node#NodeName=* }
  user=$(id -un)
  cat >"$dir/slurm.conf" <<EOF
# written by $prog start: a one-node cluster, everything under $dir
ClusterName=eilc-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.slurm.pid
SlurmdPidFile=$dir/run/slurmd.slurm.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# no cgroups needed (containers, CI): track processes by parentage, no task binding
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
# jobs share the node by CPU and memory, so several array tasks run at once
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
# no accounting database, so no sacct: the job-completion log records each job's state and
# exit code instead (sacct -c reads it), and scontrol show job keeps ended jobs for MinJobAge s
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/log/jobcomp.log
MinJobAge=900
# scancel: SIGTERM, then SIGKILL after KillWait s (eilc saves its runs within milliseconds)
KillWait=10
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
PlugStackConfig=$dir/plugstack.conf
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=$host $node State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  : >"$dir/plugstack.conf"
}

start_daemon() { # start_daemon NAME COMMAND...: foreground daemon, detached, pid file ours
  local name=$1
  shift
  # setsid: its own session, so that signals to the caller's process group (a terminal's
  # Ctrl-C, ctest) do not reach it; all descriptors redirected, so that a caller that waits
  # for its output pipe to close (ctest) is not held open by the daemon
  (cd "$dir" && exec setsid "$@" </dev/null >"$dir/log/$name.out" 2>&1) &
  echo $! >"$dir/run/$name.pid"
}

wait_for() { # wait_for SECONDS WHAT COMMAND...
  local t=$1 what=$2 i
  shift 2
  for ((i = 0; i < t * 5; i++)); do
    "$@" >/dev/null 2>&1 && return 0
    sleep 0.2
  done
  echo "$prog: timed out after ${t}s waiting for $what" >&2
  return 1
}

dump_logs() {
  local f
  for f in "$dir"/log/*; do
    [ -f "$f" ] || continue
    echo "---- $f (last 30 lines)" >&2
    tail -30 "$f" >&2
  done
}

node_ready() {
  local s
  s=$(sinfo -h -N -o %T 2>/dev/null) || return 1
  case $s in idle* | mixed* | allocated*) return 0 ;; *) return 1 ;; esac
}

cmd_start() {
  if cmd_status >/dev/null 2>&1; then
    echo "$prog: already running in $dir"
    return 0
  fi
  for name in slurmd slurmctld munged; do
    if alive "$(pid_of $name)" "$name"; then
      die "$name (pid $(pid_of $name)) of an earlier start is still running; run '$prog stop' first"
    fi
  done
  [ ${#dir} -le 60 ] || die "EILC_SLURM_DIR is ${#dir} characters long; keep it under 60 (Unix socket paths)"
  install_packages
  for c in munged mungekey slurmctld slurmd sbatch setsid; do
    command -v "$c" >/dev/null 2>&1 || die "$c not found"
  done
  mkdir -p "$dir"/{munge,state,spool,run,log}
  # munged refuses a key folder that others can write, and a socket folder that others cannot
  # enter (clients of every user connect to the socket)
  chmod 0755 "$dir" "$dir/munge"
  rm -f "$dir"/run/*.pid "$dir/munge/munge.socket" "$dir/munge/munge.socket.lock"
  [ -f "$dir/munge/munge.key" ] || mungekey --create --keyfile="$dir/munge/munge.key"
  local host ports
  host=$(hostname -s)
  ports=$(pick_ports)
  # shellcheck disable=SC2086 # two words: the two ports
  write_conf "$host" $ports
  export SLURM_CONF=$dir/slurm.conf

  start_daemon munged munged -F --key-file="$dir/munge/munge.key" \
    --socket="$dir/munge/munge.socket" --pid-file="$dir/run/munged.munge.pid" \
    --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed"
  wait_for 10 "munged" munge -S "$dir/munge/munge.socket" -n || { dump_logs; cmd_stop; exit 1; }
  start_daemon slurmctld slurmctld -D -f "$SLURM_CONF"
  wait_for 30 "slurmctld" scontrol ping || { dump_logs; cmd_stop; exit 1; }
  start_daemon slurmd slurmd -D -f "$SLURM_CONF"
  wait_for 30 "the node to be idle" node_ready || { dump_logs; sinfo -N -l >&2 || true; cmd_stop; exit 1; }
  echo "$prog: running in $dir (node $host, ports ${ports// /, })"
  echo "$prog: for the client commands: export SLURM_CONF=$SLURM_CONF"
}

# processes that belong to this cluster but are in no pid file: slurmstepd and the jobs it runs
# inherit SLURM_CONF (from the daemons' environment and the submitter's), the jobs also have a
# SLURM_JOB_ID; the shell that called this script has SLURM_CONF but no SLURM_JOB_ID
strays() {
  local p pid env ours state
  ours=$(cat "$dir"/run/{munged,slurmctld,slurmd}.pid 2>/dev/null || true)
  for p in /proc/[0-9]*; do
    pid=${p#/proc/}
    [ "$pid" != "$$" ] || continue
    env=$({ tr '\0' '\n' <"$p/environ"; } 2>/dev/null) || continue
    grep -qx "SLURM_CONF=$dir/slurm.conf" <<<"$env" || continue
    case $(readlink "$p/exe" 2>/dev/null) in
      */slurmstepd* | */slurmd* | */slurmctld* | */munged) ;;
      *) grep -q '^SLURM_JOB_ID=' <<<"$env" || continue ;;
    esac
    # the daemons of the pid files and their helpers (slurmctld's slurmscriptd) are not strays
    grep -qxF -e "$pid" -e "$(proc_ppid "$pid")" <<<"$ours" && continue
    state=$(proc_state "$pid")
    [ -n "$state" ] && [ "$state" != Z ] && echo "$pid"
  done
  return 0
}

cmd_stop() {
  export SLURM_CONF=$dir/slurm.conf
  local name pid i jobs
  # cancel the jobs first, while slurmctld and slurmd can still end them cleanly
  if alive "$(pid_of slurmctld)" slurmctld; then
    jobs=$(squeue -h -o %A 2>/dev/null | sort -u || true)
    if [ -n "$jobs" ]; then
      # shellcheck disable=SC2086 # job ids are words
      scancel $jobs 2>/dev/null || true
      for ((i = 0; i < 100; i++)); do
        [ -z "$(squeue -h -t RUNNING,COMPLETING -o %A 2>/dev/null)" ] && break
        sleep 0.2
      done
    fi
  fi
  for name in slurmd slurmctld munged; do
    pid=$(pid_of "$name")
    if alive "$pid" "$name"; then
      kill -TERM "$pid" 2>/dev/null || true
      for ((i = 0; i < 50; i++)); do
        alive "$pid" "$name" || break
        sleep 0.2
      done
      if alive "$pid" "$name"; then
        echo "$prog: $name (pid $pid) ignored SIGTERM for 10 s: SIGKILL" >&2
        kill -KILL "$pid" 2>/dev/null || true
      fi
    fi
    rm -f "$dir/run/$name.pid"
  done
  local left
  left=$(strays)
  if [ -n "$left" ]; then
    echo "$prog: left by the cluster, killed: $left" >&2
    # shellcheck disable=SC2086 # pids are words
    kill -KILL $left 2>/dev/null || true
  fi
  echo "$prog: stopped ($dir)"
}

cmd_status() {
  export SLURM_CONF=$dir/slurm.conf
  local name pid ok=0
  for name in munged slurmctld slurmd; do
    pid=$(pid_of "$name")
    if alive "$pid" "$name"; then
      echo "$name: running (pid $pid)"
    else
      echo "$name: not running"
      ok=1
    fi
  done
  if [ $ok -eq 0 ]; then
    sinfo -N -o "%10N %10T %5c %10m %P" || ok=1
    squeue || ok=1
  fi
  local left
  left=$(strays)
  [ -z "$left" ] || echo "job step daemons: $left"
  return $ok
}

case ${1:-} in
  install) install_packages ;;
  start) cmd_start ;;
  stop) cmd_stop ;;
  status) cmd_status ;;
  env) echo "export SLURM_CONF=$dir/slurm.conf" ;;
  *)
    echo "usage: $prog install|start|stop|status|env   (folder: \$EILC_SLURM_DIR, now $dir)" >&2
    exit 2
    ;;
esac
