#!/usr/bin/env bash
# End-to-end test of scripts/deploy/slurm/sweep.sbatch on a real single-node Slurm cluster that this
# script starts on loopback, in a private temp directory, on a clean Debian bookworm machine
# (as root; installs slurm-wlm and munge if missing). It runs a sweep of 4 shards as job
# arrays: shards 0-2 first (`gearsweep status` must report the sweep incomplete and name shard
# 3), then only shard 3, as a user resubmits missing shards (status must report it complete);
# every task must end COMPLETED with exit code 0. Then it runs the same sweep on one machine
# and checks the union of the shards equals it. Prints one closing line, PASS or FAIL; exit 0 or 1.
#
#   scripts/ci/slurm-local-test.sh
#
# Environment: GEARSWEEP (default target/release/gearsweep), SPEC (default
# sweeps/ring-spacing-stiffness.toml), PYTHON with pyarrow (default .venv/bin/python, else
# python3), JOB_TIMEOUT seconds for the array (default 300), KEEP_SLURM_BASE=1 keeps the temp
# directory (configs, daemon logs, task logs, datasets) for inspection. Relative paths are
# relative to the repository root (the script changes there first).
#
# Safety: no Slurm command runs before SLURM_CONF points at the private
# config (a bare Slurm client looks the controller up in DNS, off this machine); all daemons
# listen on 127.0.0.1 only and are stopped by the PIDs kept here, never by name.
set -euo pipefail
set -o errtrace

START=$SECONDS
SHARDS=4
JOB_TIMEOUT=${JOB_TIMEOUT:-300}
REASON="unexpected error"
RESULT=""
BASE="" MUNGED_PID="" CTLD_PID="" SLURMD_PID="" JOBID="" NJOBS=""

say() { echo "slurm-local-test: $*"; }
fail() {
    REASON=$*
    exit 1
}
trap 'REASON="command failed (line $LINENO): $BASH_COMMAND"' ERR
trap 'REASON="interrupted"; exit 130' INT TERM

# --- stopping: by kept PID only ---------------------------------------------------------------

alive() { # PID: a live (not zombie) process
    local stat
    stat=$(cat "/proc/$1/stat" 2>/dev/null) || return 1
    stat=${stat##*) }
    [[ ${stat%% *} != Z ]]
}

stop_pid() { # PID NAME: TERM, wait up to 10 s, then KILL; reap it
    local pid=$1 name=$2
    [[ -n $pid ]] || return 0
    if alive "$pid"; then
        kill -TERM "$pid" 2>/dev/null
        for _ in $(seq 100); do alive "$pid" || break; sleep 0.1; done
        if alive "$pid"; then
            say "$name (pid $pid) ignored SIGTERM, sending SIGKILL"
            kill -KILL "$pid" 2>/dev/null
        fi
    fi
    wait "$pid" 2>/dev/null
}

show_task_logs() {
    local f
    for f in "$BASE"/log/task-*.out; do
        [[ -e $f ]] || continue
        echo "----- $f"
        cat "$f"
    done
    [[ -e $BASE/log/jobcomp.txt ]] && { echo "----- $BASE/log/jobcomp.txt"; cat "$BASE/log/jobcomp.txt"; }
    return 0
}

cleanup() {
    local rc=$?
    set +e
    trap - ERR INT TERM
    if [[ $rc -ne 0 && -n $JOBID ]]; then
        show_task_logs
    fi
    # Cancel leftover jobs while the controller is up, and let their processes end before
    # slurmd goes (slurmstepd would outlive it). Only with our private SLURM_CONF.
    if [[ -n ${SLURM_CONF:-} && -f $SLURM_CONF && -n $CTLD_PID ]] && alive "$CTLD_PID"; then
        if [[ -n $(timeout 15 squeue -h -o %i 2>/dev/null) ]]; then
            say "cancelling leftover jobs"
            timeout 15 scancel --quiet --user="$(id -un)"
            for _ in $(seq 30); do
                [[ -z $(timeout 15 squeue -h -o %i 2>/dev/null) ]] && break
                sleep 1
            done
        fi
    fi
    # Let the job steps' slurmstepd processes end too (each holds a socket in the spool
    # directory while it runs), so that nothing of the cluster outlives slurmd.
    if [[ -n $SLURMD_PID ]]; then
        for _ in $(seq 100); do
            compgen -G "$BASE/spool/localhost_*" >/dev/null || break
            sleep 0.1
        done
        if compgen -G "$BASE/spool/localhost_*" >/dev/null; then
            say "warning: job steps still running after 10s: $(cd "$BASE/spool" && echo localhost_*)"
        fi
    fi
    stop_pid "$SLURMD_PID" slurmd
    stop_pid "$CTLD_PID" slurmctld
    stop_pid "$MUNGED_PID" munged
    if [[ -n $BASE && -d $BASE ]]; then
        if [[ ${KEEP_SLURM_BASE:-0} == 1 ]]; then
            say "kept $BASE"
        else
            rm -rf -- "$BASE"
        fi
    fi
    if [[ $rc -eq 0 && -n $RESULT ]]; then
        echo "slurm-local-test: PASS ($RESULT, $((SECONDS - START))s)"
        exit 0
    fi
    echo "slurm-local-test: FAIL ($REASON)"
    exit 1
}
trap cleanup EXIT

# Environment from an enclosing Slurm job or the user's defaults must not steer this cluster.
for v in $(compgen -e); do
    if [[ $v =~ ^(SLURM|SBATCH|SQUEUE|SINFO|SCONTROL|SCANCEL)_ ]]; then unset "$v"; fi
done

# --- inputs ---------------------------------------------------------------------------------

cd "$(dirname "${BASH_SOURCE[0]}")/../.."
REPO=$(pwd)
[[ $(id -u) -eq 0 ]] || fail "must run as root (Slurm and munge run as root here)"

GEARSWEEP=${GEARSWEEP:-target/release/gearsweep}
[[ $GEARSWEEP == */* ]] || GEARSWEEP=$(command -v "$GEARSWEEP" || echo "$GEARSWEEP")
[[ -x $GEARSWEEP ]] || fail "gearsweep binary '$GEARSWEEP' not found or not executable (cargo build --release, or GEARSWEEP=...)"
GEARSWEEP=$(realpath "$GEARSWEEP")

SPEC=${SPEC:-sweeps/ring-spacing-stiffness.toml}
[[ -f $SPEC ]] || fail "spec '$SPEC' not found"
SPEC=$(realpath "$SPEC")

if [[ -z ${PYTHON:-} ]]; then
    if [[ -x .venv/bin/python ]]; then PYTHON=.venv/bin/python; else PYTHON=python3; fi
fi
"$PYTHON" -c 'import numpy, pyarrow' 2>/dev/null \
    || fail "$PYTHON cannot import numpy and pyarrow (set PYTHON=..., see scripts/ci/requirements.txt)"

# --- install --------------------------------------------------------------------------------

bash scripts/ci/install.sh slurm
for b in munged munge unmunge slurmctld slurmd sbatch squeue sinfo scontrol scancel; do
    command -v "$b" >/dev/null || fail "$b not found after installing slurm-wlm and munge"
done

# --- private configuration ------------------------------------------------------------------

BASE=$(mktemp -d /tmp/slurm-local-test.XXXXXX)
mkdir -p "$BASE"/{munge,state,spool,run,log}
# munged refuses a socket whose directories are not searchable by all ("Socket is
# inaccessible"): BASE 0711 (not listable), its munge directory 0755.
chmod 0711 "$BASE"
chmod 0755 "$BASE/munge"
dd if=/dev/urandom of="$BASE/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$BASE/munge/munge.key"
MUNGE_SOCKET=$BASE/munge/munge.sock

write_conf() { # NODE_GEOMETRY: "CPUs=.. Boards=.. SocketsPerBoard=.. CoresPerSocket=.. ThreadsPerCore=.."
    cat >"$BASE/slurm.conf" <<EOF
ClusterName=gearsweep-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=6817
SlurmdPort=6818
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$MUNGE_SOCKET
StateSaveLocation=$BASE/state
SlurmdSpoolDir=$BASE/spool
SlurmctldPidFile=$BASE/run/slurmctld.pid
SlurmdPidFile=$BASE/run/slurmd.pid
SlurmctldLogFile=$BASE/log/slurmctld.log
SlurmdLogFile=$BASE/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$BASE/log/jobcomp.txt
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
KillWait=5
NodeName=localhost NodeAddr=127.0.0.1 NodeHostname=localhost $1 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
}

# A first config from nproc, so that SLURM_CONF is set before slurmd -C (no Slurm binary ever
# runs without it); then the node line from the geometry slurmd -C reports for this machine.
NPROC=$(nproc)
write_conf "CPUs=$NPROC Boards=1 SocketsPerBoard=1 CoresPerSocket=$NPROC ThreadsPerCore=1"
export SLURM_CONF=$BASE/slurm.conf
[[ -f $SLURM_CONF ]] || fail "private $SLURM_CONF was not written"
HW=$(slurmd -C -f "$SLURM_CONF" 2>/dev/null | head -n 1 || true)
GEOMETRY=""
for key in CPUs Boards SocketsPerBoard CoresPerSocket ThreadsPerCore; do
    [[ $HW =~ (^|[[:space:]])$key=([0-9]+) ]] || { GEOMETRY=""; break; }
    GEOMETRY+="$key=${BASH_REMATCH[2]} "
done
if [[ -n $GEOMETRY ]]; then
    write_conf "${GEOMETRY% }"
else
    say "slurmd -C gave no geometry ('$HW'), using nproc = $NPROC"
fi
say "node: $(grep '^NodeName=' "$SLURM_CONF")"

# --- daemons --------------------------------------------------------------------------------

port_busy() { # PORT: something accepts connections on it (probed on loopback only)
    if command -v ss >/dev/null && [[ -n $(ss -Htln "sport = :$1" 2>/dev/null) ]]; then
        return 0
    fi
    timeout 2 bash -c "exec 3<>/dev/tcp/127.0.0.1/$1" 2>/dev/null
}
for port in 6817 6818; do
    if port_busy "$port"; then fail "port $port is already in use (another slurmctld/slurmd running?)"; fi
done

retry() { # TRIES SLEEP COMMAND...: until COMMAND succeeds
    local tries=$1 pause=$2
    shift 2
    for _ in $(seq "$tries"); do
        "$@" && return 0
        sleep "$pause"
    done
    return 1
}

need_alive() { # PID NAME: fail with the end of its logs if it has exited
    alive "$1" && return 0
    tail -n 20 "$BASE/log/$2".* 2>/dev/null || true
    fail "$2 exited at start (logs: $BASE/log/$2.*)"
}

munge_ok() { munge -n -S "$MUNGE_SOCKET" 2>/dev/null | unmunge -S "$MUNGE_SOCKET" >/dev/null 2>&1; }
ctld_ok() { scontrol ping 2>/dev/null | grep -q 'is UP'; }
node_idle() { [[ $(sinfo -h -N -n localhost -o %t 2>/dev/null) == idle ]]; }

munged -F --key-file="$BASE/munge/munge.key" --socket="$MUNGE_SOCKET" \
    --pid-file="$BASE/run/munged.pid" --seed-file="$BASE/munge/munge.seed" \
    --log-file="$BASE/log/munged.log" >"$BASE/log/munged.out" 2>&1 &
MUNGED_PID=$!
retry 50 0.1 munge_ok || { need_alive "$MUNGED_PID" munged; fail "munge -n | unmunge never succeeded"; }

slurmctld -D -f "$SLURM_CONF" >"$BASE/log/slurmctld.out" 2>&1 &
CTLD_PID=$!
retry 50 0.2 ctld_ok || { need_alive "$CTLD_PID" slurmctld; fail "scontrol ping never reported UP"; }

slurmd -D -N localhost -f "$SLURM_CONF" >"$BASE/log/slurmd.out" 2>&1 &
SLURMD_PID=$!
retry 60 0.5 node_idle || {
    need_alive "$SLURMD_PID" slurmd
    sinfo -N 2>&1 | sed 's/^/  /'
    fail "node never became idle (log: $BASE/log/slurmd.log)"
}
say "cluster up in $((SECONDS - START))s (munged $MUNGED_PID, slurmctld $CTLD_PID, slurmd $SLURMD_PID)"

# --- the job array --------------------------------------------------------------------------

OUT=$BASE/sharded

run_array() { # TASKS...: submit those shards as one array, wait, require COMPLETED exit 0
    local list
    list=$(IFS=,; echo "$*")
    JOBID=$(sbatch --parsable --array="$list" --cpus-per-task=1 \
        --chdir="$BASE" --output="$BASE/log/task-%A_%a.out" \
        --export="ALL,GEARSWEEP=$GEARSWEEP,SPEC=$SPEC,OUT=$OUT,SHARDS=$SHARDS" \
        "$REPO/scripts/deploy/slurm/sweep.sbatch") || fail "sbatch refused the array --array=$list"
    JOBID=${JOBID%%;*}
    say "submitted array job $JOBID (--array=$list of $SHARDS shards)"

    # Wait until squeue no longer lists the array (bounded).
    local deadline=$((SECONDS + JOB_TIMEOUT)) queued
    while :; do
        queued=$(squeue -h -j "$JOBID" -o '%i %T' 2>&1) || {
            alive "$CTLD_PID" || fail "slurmctld died while the array ran"
            # An unknown job id (already purged) is an error for squeue: nothing is queued.
            [[ $queued == *"Invalid job id"* ]] || fail "squeue failed: $queued"
            queued=""
        }
        [[ -z $queued ]] && break
        ((SECONDS < deadline)) || fail "array job $JOBID still queued after ${JOB_TIMEOUT}s: ${queued//$'\n'/, }"
        sleep 1
    done

    # Each task's final state and exit code from the jobcomp file (one line per finished
    # task; the record may land just after squeue stops listing the task).
    task_record() { # TASK: the last jobcomp line of that task of our array
        grep -E "(^| )ArrayJobId=$JOBID( |$)" "$BASE/log/jobcomp.txt" 2>/dev/null \
            | grep -E "(^| )ArrayTaskId=$1( |$)" | tail -n 1
    }
    all_recorded() {
        local t
        for t in "$@"; do [[ -n $(task_record "$t") ]] || return 1; done
    }
    retry 20 0.5 all_recorded "$@" || true
    local bad=() t rec state code
    for t in "$@"; do
        rec=$(task_record "$t")
        state=$(grep -oE '(^| )JobState=[^ ]+' <<<"$rec" | cut -d= -f2 || true)
        code=$(grep -oE '(^| )ExitCode=[^ ]+' <<<"$rec" | cut -d= -f2 || true)
        say "task $t: ${state:-no record} exit ${code:-?}"
        [[ $state == COMPLETED && $code == 0:0 ]] || bad+=("$t:${state:-no-record}:${code:-?}")
    done
    ((${#bad[@]} == 0)) || fail "array tasks not COMPLETED with exit 0: ${bad[*]}"
}

# --- shards 0-2 first: the sweep is incomplete and status names shard 3 ---------------------

run_array 0 1 2
st_out=$("$GEARSWEEP" status "$OUT" 2>&1) && st=0 || st=$?
sed 's/^/  /' <<<"$st_out"
((st == 1)) || fail "gearsweep status exited $st with shard 3 not run (want 1: incomplete)"
[[ $st_out == *"--array=3 "* ]] || fail "gearsweep status did not name shard 3 for resubmission"

# --- resubmit only the missing shard, as a cluster user would ---------------------------------

run_array 3
st_out=$("$GEARSWEEP" status "$OUT" 2>&1) && st=0 || st=$?
sed 's/^/  /' <<<"$st_out"
((st == 0)) || fail "gearsweep status $OUT exited $st after every shard ran (want 0: complete)"

"$GEARSWEEP" run "$SPEC" --out "$BASE/single" --quiet || fail "single-machine run of $SPEC failed"

cmp_out=$("$PYTHON" "$REPO/scripts/ci/compare_datasets.py" "$OUT" "$BASE/single" 2>&1) && cmp=0 || cmp=$?
sed 's/^/  /' <<<"$cmp_out"
((cmp == 0)) || fail "union of the $SHARDS shards differs from the single run (compare_datasets exit $cmp)"
[[ $cmp_out =~ EQUAL\ \(([0-9]+)\ jobs ]] && NJOBS=${BASH_REMATCH[1]}

RESULT="$SHARDS shards, ${NJOBS:-?} jobs, union == single run"
exit 0
