#!/usr/bin/env bash
# A real one-node Slurm cluster on this machine (issue 19): munged, slurmctld and slurmd started as root in a
# temporary directory, driven by bench/study/study.py with the real driver.
#
#   tests/study/slurm_engine.sh DRIVER [WORKDIR]
#
# 1. a study of 4 tiny runs (resolution 4, 0.01 ms) submitted as an array; the collector runs while the
#    tasks run and must leave jobs.txt and every job.json untouched; the collected table must equal, in
#    every deterministic column (outcome, Fc, Ff, chip metrics, particles, steps, sha256 of the force
#    series), the table of the same study run by the GNU parallel engine;
# 2. faults: a running task is cancelled with scancel (SIGTERM): it must write its restart file; the
#    resubmitted study continues it (--restart) and its force series must be bit-identical to the same job
#    run uninterrupted by GNU parallel; a task that exits 3 must be listed as unstable with its reason;
# 3. a CF x rake study at resolution 6 (bench/study/examples/cf_rake.toml, shortened; see CF_RAKE below)
#    when STUDY_CF_RAKE=1: the same table on both engines.
# The daemons are stopped in every case (trap). Where Slurm cannot be started (not root, packages missing,
# a daemon that does not come up), the script prints SKIPPED with the reason and exits 77 (CTest
# SKIP_RETURN_CODE): never a pass.
set -uo pipefail
DRIVER=$(readlink -f "${1:?usage: slurm_engine.sh DRIVER [WORKDIR]}")
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
STUDY="/usr/bin/python3 $REPO/bench/study/study.py"
SKIP=77
WAIT_S=${STUDY_SLURM_WAIT_S:-300}   # bound on every wait for the cluster [s]

skip() { echo "SKIPPED: $*"; exit $SKIP; }
fail() { echo "FAILED: $*"; dump_logs; exit 1; }

[ "$(id -u)" -eq 0 ] || skip "needs root to start munged, slurmctld and slurmd (CI runs as root)"
for c in munged slurmctld slurmd sbatch squeue scancel sinfo scontrol parallel; do
  command -v "$c" >/dev/null || skip "$c not installed (.ci/setup installs slurm-wlm munge parallel)"
done
[ -x "$DRIVER" ] || { echo "FAILED: driver $DRIVER not executable"; exit 1; }

WORK=${2:-}
if [ -n "$WORK" ]; then rm -rf "$WORK"; mkdir -p "$WORK"; else WORK=$(mktemp -d /tmp/cc_slurm.XXXXXX); fi
WORK=$(readlink -f "$WORK")
T=$WORK/cluster
mkdir -p "$T"/{munge,state,spool,log}
chmod 700 "$T/munge"
PIDS=()

dump_logs() {
  for f in "$T"/log/*.log; do [ -f "$f" ] && { echo "--- $f (tail)"; tail -n 25 "$f"; }; done
}
cleanup() {
  # the daemons this script started, by their own pids; then anything left of the jobs on this node
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null
  done
}
trap cleanup EXIT
trap 'exit 1' INT TERM

free_port() { /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
NODE=$(hostname -s)
CPUS=$(nproc)
MEM_MB=$(awk '/^MemTotal:/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)  # below what slurmd finds
CTLD_PORT=$(free_port)
SLURMD_PORT=$(free_port)
while [ "$SLURMD_PORT" = "$CTLD_PORT" ]; do SLURMD_PORT=$(free_port); done

# ---- munge: a fresh key, its own socket
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$T/munge/munge.key"
SOCK=$T/munge/munge.socket
munged --force --socket="$SOCK" --key-file="$T/munge/munge.key" --pid-file="$T/munge/munged.pid" \
       --log-file="$T/log/munged.log" --seed-file="$T/munge/munged.seed" \
  || skip "munged did not start: $(tail -n 3 "$T/log/munged.log" 2>/dev/null)"
for _ in $(seq 50); do [ -s "$T/munge/munged.pid" ] && break; sleep 0.1; done
PIDS+=("$(cat "$T/munge/munged.pid")")
echo | munge --socket="$SOCK" | unmunge --socket="$SOCK" >/dev/null 2>&1 || skip "munge round trip failed"

# ---- slurm.conf: one node (this machine, 127.0.0.1), one partition
export SLURM_CONF=$T/slurm.conf
cat > "$SLURM_CONF" <<EOF
ClusterName=cctest
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
AuthType=auth/munge
AuthInfo=socket=$SOCK
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
# scancel: SIGTERM, then SIGKILL after KillWait [s]: the driver finishes its step and writes its restart file
KillWait=30
MinJobAge=600
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -c -f "$SLURM_CONF" > "$T/log/slurmctld.out" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" -N "$NODE" > "$T/log/slurmd.out" 2>&1 &
PIDS+=($!)
up=""
for _ in $(seq 100); do
  st=$(sinfo -h -n "$NODE" -o %T 2>/dev/null | head -n 1)
  case "$st" in idle*|mixed*|allocated*) up=1; break ;; esac
  sleep 0.3
done
if [ -z "$up" ]; then
  echo "node state: ${st:-none}"; dump_logs; cat "$T"/log/*.out 2>/dev/null | tail -n 20
  skip "the one-node cluster did not come up within 30 s (node state '${st:-none}')"
fi
echo "slurm up: node $NODE, $CPUS CPUs, slurmctld port $CTLD_PORT ($(sinfo -V))"

# wait_job ID: until no task of the job is queued or running (bounded); the collector runs meanwhile
wait_job() {
  local id=$1 t0=$SECONDS
  while [ -n "$(squeue -h -j "$id" -o %i 2>/dev/null)" ]; do
    [ $((SECONDS - t0)) -lt "$WAIT_S" ] || { scancel "$id"; fail "job $id still queued/running after $WAIT_S s"; }
    [ -n "${COLLECT_WHILE:-}" ] && { $STUDY collect "$COLLECT_WHILE" --driver "$DRIVER" --out "$COLLECT_OUT" \
                                       >/dev/null 2>&1 || fail "collect while running failed"; COLLECTED=$((COLLECTED + 1)); }
    sleep 0.5
  done
}
submit() {  # submit STUDYFILE OUT: prints the job id
  local line
  line=$($STUDY slurm "$1" --driver "$DRIVER" --out "$2" --submit) || fail "study.py slurm --submit failed: $line"
  echo "$line" | sed -n 's/^submitted job \([0-9]*\).*/\1/p'
}
fingerprint() {  # jobs.txt and every job.json: name, inode, mtime, content hash
  (cd "$1" && for f in jobs.txt */job.json; do echo "$f $(stat -c '%i %Y' "$f") $(sha256sum < "$f")"; done)
}

# ---- 1. four tiny runs on both engines
cat > "$WORK/tiny.toml" <<'EOF'
[study]
name = "tiny"
[base]
scene = "orthogonal"
resolution = 4
t-end-ms = 0.01
threads = 1
frames = 1
quiet = true
[[grid]]
tool = ["fem"]
cf = [0, 0.17, 0.3]
[[grid]]
tool = ["sph"]
EOF
t0=$SECONDS
$STUDY run "$WORK/tiny.toml" --driver "$DRIVER" --out "$WORK/tiny_parallel" --jobs 2 > "$WORK/tiny_parallel.log" 2>&1 \
  || fail "GNU parallel engine: $(tail -n 5 "$WORK/tiny_parallel.log")"
echo "GNU parallel engine: 4 jobs in $((SECONDS - t0)) s"
t0=$SECONDS
id=$(submit "$WORK/tiny.toml" "$WORK/tiny_slurm")
[ -n "$id" ] || fail "no job id from sbatch"
before=$(fingerprint "$WORK/tiny_slurm")
COLLECT_WHILE=$WORK/tiny.toml COLLECT_OUT=$WORK/tiny_slurm COLLECTED=0
wait_job "$id"
COLLECT_WHILE=""
echo "Slurm engine: array job $id, 4 tasks in $((SECONDS - t0)) s; the collector ran $COLLECTED times meanwhile"
[ "$COLLECTED" -ge 1 ] || fail "the collector never ran while the tasks ran"
[ "$(fingerprint "$WORK/tiny_slurm")" = "$before" ] || fail "the collector or the tasks changed jobs.txt or a job.json"
$STUDY collect "$WORK/tiny.toml" --driver "$DRIVER" --out "$WORK/tiny_slurm" > "$WORK/tiny_slurm.log" 2>&1 \
  || fail "collect: $(tail -n 5 "$WORK/tiny_slurm.log")"
grep -q "^4 jobs: 4 completed" "$WORK/tiny_slurm.log" || fail "not 4 completed: $(head -n 8 "$WORK/tiny_slurm.log")"
$STUDY compare "$WORK/tiny_parallel/study.csv" "$WORK/tiny_slurm/study.csv" || fail "the engines' tables differ"
for f in "$WORK"/tiny_slurm/*/result.json; do
  grep -q "\"slurm_job\": \"${id}_" "$f" || fail "$f was not run by array job $id"
done

# ---- 2. faults: scancel of a running task, resubmission; a task that exits 3
cat > "$WORK/faults.toml" <<'EOF'
[study]
name = "faults"
[base]
scene = "orthogonal"
threads = 1
frames = 1
quiet = true
[[grid]]
tool = ["fem"]
cf = [0.17]
resolution = [6]
t-end-ms = [0.1]
[[grid]]
tool = ["sph"]
resolution = [4]
t-end-ms = [0.01]
rho-ratio-max = [1.001]
EOF
LONG=tool-fem_cf-0.17_resolution-6_t-end-ms-0.1
UNST=tool-sph_resolution-4_t-end-ms-0.01_rho-ratio-max-1.001
$STUDY run "$WORK/faults.toml" --driver "$DRIVER" --out "$WORK/faults_parallel" --jobs 2 > "$WORK/faults_parallel.log" 2>&1 &
ref_pid=$!
id=$(submit "$WORK/faults.toml" "$WORK/faults_slurm")
[ -n "$id" ] || fail "no job id from sbatch"
# the long task: cancel it 1.5 s after its driver started (it needs about 10 s on an idle core)
t0=$SECONDS
task=""
while [ -z "$task" ]; do
  [ $((SECONDS - t0)) -lt "$WAIT_S" ] || fail "the long task never ran"
  task=$(squeue -h -j "$id" -t RUNNING -o '%i %k' 2>/dev/null | awk '{print $1}' | while read -r t; do
           f=$(scontrol show job "$t" 2>/dev/null | tr ' ' '\n' | sed -n 's/^Command=//p')
           line=$(sed -n "$(( ${t##*_} + 1 ))p" "$(dirname "$f")/$(basename "$f" .sbatch).jobs.txt" 2>/dev/null)
           case "$line" in *"$LONG"*) echo "$t" ;; esac
         done)
  sleep 0.3
done
for _ in $(seq 100); do grep -q "cutcompare" "$WORK/faults_slurm/$LONG/driver.log" 2>/dev/null && break; sleep 0.1; done
sleep 1.5
[ -e "$WORK/faults_slurm/$LONG/result.json" ] && fail "the long task ended before it could be cancelled"
scancel "$task"
wait_job "$id"
/usr/bin/python3 - "$WORK/faults_slurm/$LONG" <<'EOF' || fail "scancel did not leave an interrupted job with a restart file"
import json, os, sys
d = sys.argv[1]
r = json.load(open(os.path.join(d, "result.json")))
print("cancelled task: rc %s, status %s, stopped by %s, restart file %s" % (
    r["rc"], r.get("status"), r["segments"][-1]["stopped_by"], os.path.exists(os.path.join(d, "run.restart"))))
assert r["rc"] == 143 and not r["final"] and r.get("status") == "interrupted", r
assert os.path.exists(os.path.join(d, "run.restart"))
EOF
id2=$(submit "$WORK/faults.toml" "$WORK/faults_slurm")
[ -n "$id2" ] || fail "resubmission: no job id"
wait_job "$id2"
wait "$ref_pid" || fail "GNU parallel reference of the fault study failed"
$STUDY collect "$WORK/faults.toml" --driver "$DRIVER" --out "$WORK/faults_slurm" > "$WORK/faults_slurm.log" 2>&1
/usr/bin/python3 - "$WORK" "$LONG" "$UNST" <<'EOF' || fail "fault checks"
import csv, json, os, sys
import h5py, numpy as np
work, long_, unst = sys.argv[1:4]
r = json.load(open(os.path.join(work, "faults_slurm", long_, "result.json")))
segs = [(s["rc"], s["restart"]) for s in r["segments"]]
print("resubmitted task: segments (exit, restarted) %s, status %s" % (segs, r.get("status")))
assert segs == [(143, False), (0, True)], segs
assert "--restart" in r["command"]
a = h5py.File(os.path.join(work, "faults_slurm", long_, "run.h5"), "r")
b = h5py.File(os.path.join(work, "faults_parallel", long_, "run.h5"), "r")
for k in ("t_s", "Fc_N", "Ff_N"):
    x, y = a["force"][k][()], b["force"][k][()]
    assert x.shape == y.shape and np.array_equal(x, y), "force series %s differs after restart" % k
print("restarted force series bit-identical to the uninterrupted run: %d samples" % a["force"]["t_s"].shape[0])
rows = {x["job"]: x for x in csv.DictReader(open(os.path.join(work, "faults_slurm", "study.csv")))}
u = rows[unst]
print("exit-3 task: outcome %r, reason %r, Fc %r" % (u["outcome"], u["reason"], u["Fc_N"]))
assert u["outcome"] == "unstable (exit 3)" and "density ratio" in u["reason"] and u["Fc_N"] == ""
EOF
$STUDY compare "$WORK/faults_parallel/study.csv" "$WORK/faults_slurm/study.csv" || fail "fault study: tables differ"

# ---- 3. optional: the CF x rake design at resolution 6 on both engines
if [ "${STUDY_CF_RAKE:-0}" = 1 ]; then
  sed -e "s/^t-end-ms = .*/t-end-ms = ${STUDY_CF_RAKE_T_MS:-0.2}/" -e "s/, 0.2 ms:/, ${STUDY_CF_RAKE_T_MS:-0.2} ms:/" "$REPO/bench/study/examples/cf_rake.toml" > "$WORK/cf_rake.toml"
  t0=$SECONDS
  $STUDY run "$WORK/cf_rake.toml" --driver "$DRIVER" --out "$WORK/cf_rake_parallel" --jobs "$CPUS" \
    > "$WORK/cf_rake_parallel.log" 2>&1 || fail "cf x rake, GNU parallel"
  echo "cf x rake on GNU parallel: $((SECONDS - t0)) s"
  t0=$SECONDS
  WAIT_S=$((WAIT_S * 10))
  id=$(submit "$WORK/cf_rake.toml" "$WORK/cf_rake_slurm")
  wait_job "$id"
  echo "cf x rake on Slurm: $((SECONDS - t0)) s"
  $STUDY collect "$WORK/cf_rake.toml" --driver "$DRIVER" --out "$WORK/cf_rake_slurm" | head -n 1
  $STUDY compare "$WORK/cf_rake_parallel/study.csv" "$WORK/cf_rake_slurm/study.csv" || fail "cf x rake tables differ"
fi
echo "PASSED: Slurm engine (tables equal to GNU parallel's, scancel + resubmission bit-identical, exit 3 listed)"
