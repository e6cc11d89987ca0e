#!/usr/bin/env bash
# Single-node SLURM cluster on localhost, for testing the Snakemake SLURM
# executor (tests/test_slurm.py).  Debian/Ubuntu packages, root, no systemd.
#
#   bash workflow/cluster/local-slurm.sh start    # install if missing, start, wait until idle
#   bash workflow/cluster/local-slurm.sh stop     # stop what *this script* started
#   bash workflow/cluster/local-slurm.sh status   # exit 0 when up and the node is usable
#   bash workflow/cluster/local-slurm.sh env      # print the facts as KEY=VALUE lines
#
# Environment:
#   LOCAL_SLURM_DIR          state/spool/log/pid folder   (default /tmp/dambreak-slurm)
#   LOCAL_SLURM_PARTITION    partition name                (default debug)
#   LOCAL_SLURM_MIN_JOB_AGE  MinJobAge in seconds          (default 600; must stay well
#                            above the executor's status-check interval, <=180 s)
#   LOCAL_SLURM_WAIT         seconds to wait for the node to turn idle (default 90)
#   LOCAL_SLURM_NO_INSTALL=1 never run apt-get (fail instead)
#
# Exit codes: 0 ok, 1 failure, 3 cannot run here (not root / no apt-get / packages missing).
#
# Daemons are stopped only by the PIDs recorded in $LOCAL_SLURM_DIR/*.pid (and only
# if /proc/PID/comm still names the daemon); a munged that was already running
# when `start` ran is reused and left alone.  /etc/slurm/slurm.conf is written by
# this script (the slurm-jobstep executor drops SLURM_CONF before its inner srun,
# so a private config path is not enough); a pre-existing file that this script
# did not write is backed up and restored by `stop`.
set -euo pipefail

STATE="${LOCAL_SLURM_DIR:-/tmp/dambreak-slurm}"
PARTITION="${LOCAL_SLURM_PARTITION:-debug}"
MIN_JOB_AGE="${LOCAL_SLURM_MIN_JOB_AGE:-600}"
WAIT_S="${LOCAL_SLURM_WAIT:-90}"
CONF=/etc/slurm/slurm.conf
MARKER="# written by dambreak-sph workflow/cluster/local-slurm.sh"
PACKAGES=(slurmctld slurmd slurm-client munge)
export PATH="/usr/sbin:/usr/bin:/sbin:/bin:${PATH:-}"

log() { printf '[local-slurm] %s\n' "$*" >&2; }
die() { log "ERROR: $*"; exit 1; }
cannot() { log "UNAVAILABLE: $*"; exit 3; }

need_root() {
    [[ $(id -u) -eq 0 ]] || cannot "must run as root (uid $(id -u)) to install and run SLURM"
}

have_binaries() {
    local b
    for b in slurmctld slurmd sbatch srun sinfo squeue scontrol munged munge unmunge; do
        command -v "$b" >/dev/null 2>&1 || return 1
    done
}

install_packages() {
    have_binaries && return 0
    [[ "${LOCAL_SLURM_NO_INSTALL:-0}" != 1 ]] || cannot "SLURM/munge not installed and LOCAL_SLURM_NO_INSTALL=1"
    command -v apt-get >/dev/null 2>&1 || cannot "SLURM/munge not installed and no apt-get on this machine"
    log "installing ${PACKAGES[*]} with apt-get"
    local t0=$SECONDS
    export DEBIAN_FRONTEND=noninteractive
    if ! apt-get install -y -q "${PACKAGES[@]}" >"$STATE/apt.log" 2>&1; then
        log "apt-get install failed; running apt-get update and retrying"
        apt-get update -q >>"$STATE/apt.log" 2>&1 || true
        apt-get install -y -q "${PACKAGES[@]}" >>"$STATE/apt.log" 2>&1 || {
            tail -n 20 "$STATE/apt.log" >&2
            cannot "apt-get install ${PACKAGES[*]} failed (log: $STATE/apt.log)"
        }
    fi
    have_binaries || die "packages installed but binaries still missing"
    log "installed in $((SECONDS - t0)) s"
}

# pid_alive NAME: true if $STATE/NAME.pid holds a live process whose comm is NAME
pid_alive() {
    local name=$1 f="$STATE/$1.pid" pid
    [[ -s $f ]] || return 1
    pid=$(tr -dc '0-9' <"$f")
    [[ -n $pid && -r /proc/$pid/comm ]] || return 1
    [[ $(cat "/proc/$pid/comm" 2>/dev/null) == "$name" ]] || return 1
    ! proc_gone "$pid"
}

# proc_gone PID: true if PID no longer exists or is a zombie (init may reap late)
proc_gone() {
    local st
    st=$(sed -n 's/^State:[[:space:]]*\([A-Z]\).*/\1/p' "/proc/$1/status" 2>/dev/null) || return 0
    [[ -z $st || $st == Z || $st == X ]]
}

pid_of() { tr -dc '0-9' <"$STATE/$1.pid"; }

munge_ok() { munge -n 2>/dev/null | unmunge >/dev/null 2>&1; }

start_munge() {
    if munge_ok; then
        if pid_alive munged; then log "munged already running (pid $(pid_of munged), ours)"
        else log "a working munged is already running (not started by this script; left alone)"; fi
        return 0
    fi
    id munge >/dev/null 2>&1 || die "no 'munge' user (munge package broken?)"
    install -d -o munge -g munge -m 0700 /etc/munge /var/lib/munge /var/log/munge
    install -d -o munge -g munge -m 0755 /run/munge
    if [[ ! -s /etc/munge/munge.key ]]; then
        log "creating /etc/munge/munge.key"
        if command -v mungekey >/dev/null 2>&1; then
            mungekey --create --keyfile=/etc/munge/munge.key --force
        else
            dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
        fi
    fi
    chown munge:munge /etc/munge/munge.key
    chmod 0400 /etc/munge/munge.key
    # a stale socket/pid from a killed munged makes the new one refuse to start
    if ! pgrep -u munge -x munged >/dev/null 2>&1; then
        rm -f /run/munge/munge.socket.2 /run/munge/munge.socket.2.lock /run/munge/munged.pid
    fi
    runuser -u munge -- munged --pid-file=/run/munge/munged.pid \
        >>"$STATE/log/munged.out" 2>&1 || {
        tail -n 20 /var/log/munge/munged.log "$STATE/log/munged.out" 2>/dev/null >&2 || true
        die "munged failed to start"
    }
    local _
    for _ in $(seq 50); do
        munge_ok && break
        sleep 0.1
    done
    munge_ok || { tail -n 20 /var/log/munge/munged.log >&2 || true; die "munge -n | unmunge fails"; }
    cp /run/munge/munged.pid "$STATE/munged.pid"
    log "munged started (pid $(pid_of munged))"
}

write_conf() {
    local host node_line realmem mem cpus
    host=$(hostname -s)
    # e.g. "NodeName=vm CPUs=2 Boards=1 SocketsPerBoard=1 CoresPerSocket=2 ThreadsPerCore=1 RealMemory=24105"
    node_line=$(slurmd -C 2>/dev/null | grep -m1 '^NodeName=') || die "slurmd -C printed no NodeName line"
    realmem=$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<<"$node_line")
    [[ -n $realmem ]] || die "no RealMemory in: $node_line"
    mem=$(( realmem * 9 / 10 ))               # a bit below what slurmd detects
    node_line=$(sed "s/RealMemory=[0-9]*/RealMemory=$mem/; s/^NodeName=[^ ]*/NodeName=$host/" <<<"$node_line")
    cpus=$(sed -n 's/.*CPUs=\([0-9]*\).*/\1/p' <<<"$node_line")
    if [[ -e $CONF ]] && ! grep -qF "$MARKER" "$CONF"; then
        if [[ ! -e $STATE/slurm.conf.orig ]]; then
            cp -p "$CONF" "$STATE/slurm.conf.orig"
            log "backed up existing $CONF to $STATE/slurm.conf.orig (restored by stop)"
        fi
    fi
    mkdir -p /etc/slurm
    cat >"$CONF.tmp.$$" <<EOF
$MARKER
# state folder: $STATE ; restored/removed by 'local-slurm.sh stop'
ClusterName=localcluster
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
SwitchType=switch/none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=500
ReturnToService=2
# reject (instead of queueing forever, Reason=PartitionConfig) jobs that ask for more CPUs/memory than the node has
EnforcePartLimits=ALL
MinJobAge=$MIN_JOB_AGE
KillWait=5
InactiveLimit=0
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
$node_line NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=$PARTITION Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
    mv "$CONF.tmp.$$" "$CONF"
    chmod 0644 "$CONF"
    log "wrote $CONF (node $host, CPUs=$cpus, RealMemory=$mem of $realmem MB, partition $PARTITION)"
}

node_state() { sinfo -h -N -p "$PARTITION" -o '%t' 2>/dev/null | head -n1; }

wait_idle() {
    local t0=$SECONDS st="" resumed=0
    while (( SECONDS - t0 < WAIT_S )); do
        st=$(node_state || true)
        case $st in
            idle|mix|alloc|comp) log "node is $st after $((SECONDS - t0)) s"; return 0 ;;
            down*|drain*|drng*|fail*)
                if (( ! resumed )); then
                    log "node is '$st'; resuming it"
                    scontrol update NodeName="$(hostname -s)" State=RESUME >/dev/null 2>&1 || true
                    resumed=1
                fi ;;
        esac
        pid_alive slurmctld || break
        pid_alive slurmd || break
        sleep 0.5
    done
    log "node not idle after $((SECONDS - t0)) s (state '${st:-none}'); sinfo:"
    sinfo -N -l >&2 2>&1 || true
    scontrol show node >&2 2>&1 || true
    log "--- tail $STATE/log/slurmctld.log"; tail -n 25 "$STATE/log/slurmctld.log" >&2 2>/dev/null || true
    log "--- tail $STATE/log/slurmd.log";    tail -n 25 "$STATE/log/slurmd.log" >&2 2>/dev/null || true
    die "SLURM did not come up (state folder $STATE)"
}

start_daemon() {   # start_daemon NAME ARGS...
    local name=$1; shift
    if pid_alive "$name"; then log "$name already running (pid $(pid_of "$name"))"; return 0; fi
    rm -f "$STATE/$name.pid"
    "$name" "$@" >>"$STATE/log/$name.out" 2>&1 || {
        tail -n 25 "$STATE/log/$name.out" "$STATE/log/$name.log" >&2 2>/dev/null || true
        die "$name failed to start"
    }
    local _
    for _ in $(seq 100); do pid_alive "$name" && break; sleep 0.1; done
    pid_alive "$name" || {
        tail -n 25 "$STATE/log/$name.out" "$STATE/log/$name.log" >&2 2>/dev/null || true
        die "$name exited right after start"
    }
    log "$name started (pid $(pid_of "$name"))"
}

cmd_start() {
    need_root
    local t0=$SECONDS
    mkdir -p "$STATE/log" "$STATE/ctld" "$STATE/spool"
    chmod 0755 "$STATE"
    install_packages
    if pid_alive slurmctld && pid_alive slurmd && munge_ok && grep -qF "$MARKER" "$CONF" 2>/dev/null; then
        log "already running"
        wait_idle
        return 0
    fi
    start_munge
    # rewrite the config only while no daemon of ours uses it
    if ! pid_alive slurmctld && ! pid_alive slurmd; then
        write_conf
    fi
    # -c: a throw-away test cluster needs no recovered job state
    start_daemon slurmctld -c
    start_daemon slurmd
    wait_idle
    log "up in $((SECONDS - t0)) s: partition $PARTITION, config $CONF, state $STATE"
}

stop_pid() {   # stop_pid NAME
    local name=$1 pid _
    pid_alive "$name" || { rm -f "$STATE/$name.pid"; return 0; }
    pid=$(pid_of "$name")
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 100); do
        proc_gone "$pid" && break
        sleep 0.1
    done
    if ! proc_gone "$pid"; then
        log "$name (pid $pid) ignored SIGTERM for 10 s; sending SIGKILL"
        kill -KILL "$pid" 2>/dev/null || true
        sleep 0.2
    fi
    rm -f "$STATE/$name.pid"
    log "stopped $name (pid $pid)"
}

cmd_stop() {
    need_root
    [[ -d $STATE ]] || { log "nothing to stop ($STATE does not exist)"; return 0; }
    if pid_alive slurmctld; then
        # cancel leftover jobs of this throw-away cluster so that no job step survives slurmd
        local jobs _
        mapfile -t jobs < <(squeue -h -o %i 2>/dev/null)
        if (( ${#jobs[@]} )); then
            log "cancelling leftover jobs: ${jobs[*]}"
            scancel --quiet "${jobs[@]}" 2>/dev/null || true
            for _ in $(seq 20); do
                [[ -z $(squeue -h -t PD,R,CG,S -o %i 2>/dev/null) ]] && break
                sleep 0.5
            done
        fi
    fi
    stop_pid slurmd
    stop_pid slurmctld
    stop_pid munged
    if [[ -e $STATE/slurm.conf.orig ]]; then
        cp -p "$STATE/slurm.conf.orig" "$CONF" && rm -f "$STATE/slurm.conf.orig"
        log "restored the original $CONF"
    elif grep -qF "$MARKER" "$CONF" 2>/dev/null; then
        rm -f "$CONF"
        log "removed $CONF"
    fi
}

cmd_status() {
    local rc=0 n
    for n in munged slurmctld slurmd; do
        if pid_alive "$n"; then echo "$n: running (pid $(pid_of "$n"))"
        elif [[ $n == munged ]] && munge_ok 2>/dev/null; then echo "munged: running (not started by this script)"
        else echo "$n: not running"; rc=1; fi
    done
    if (( rc == 0 )); then
        sinfo || rc=1
        case $(node_state) in idle|mix|alloc|comp) ;; *) rc=1 ;; esac
    fi
    return $rc
}

cmd_env() {
    echo "LOCAL_SLURM_DIR=$STATE"
    echo "LOCAL_SLURM_PARTITION=$PARTITION"
    echo "LOCAL_SLURM_CONF=$CONF"
    echo "LOCAL_SLURM_NODE=$(hostname -s)"
}

case "${1:-}" in
    start)  cmd_start ;;
    stop)   cmd_stop ;;
    status) cmd_status ;;
    env)    cmd_env ;;
    *) echo "usage: $0 start|stop|status|env" >&2; exit 2 ;;
esac
