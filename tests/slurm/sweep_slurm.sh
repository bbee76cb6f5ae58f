#!/usr/bin/env bash
# ctest label `slurm` (tests/CMakeLists.txt): `spikenerf sweep --slurm` through a real one-node
# Slurm that scripts/slurm-local brings up on this machine.
#
#   sweep_slurm.sh start SOURCE_DIR BUILD_DIR    fixture setup: scripts/slurm-local start
#   sweep_slurm.sh stop  SOURCE_DIR BUILD_DIR    fixture cleanup: stops it if `start` started it
#   sweep_slurm.sh run   SOURCE_DIR BUILD_DIR SPIKENERF
#
# `run`: a 6-point sweep (tiny model, 8x8 crop, golden) with --jobs 1 locally and as a Slurm
# array job; one array task is scancel'ed while its point runs, --collect must name the lost
# point, --resubmit must finish the sweep, and the merged results must equal the local ones point
# by point on every deterministic key (`sweep --compare`, reports::compare_results). Also: the
# --dry-run script passes `sbatch --test-only`.
# When Slurm cannot run here (packages missing, not root) the test is skipped (exit 77), except
# under CI=true, where that is a failure.
set -euo pipefail
mode=$1 src=$2 bld=$3
marker=$bld/slurm_fixture.started

unavailable() {
  echo "sweep_slurm: $*" >&2
  if [ "${CI:-}" = true ]; then
    echo "sweep_slurm: FAIL: CI=true needs a working local Slurm (scripts/bootstrap installs slurm-wlm and munge; run as root)" >&2
    exit 1
  fi
  echo "sweep_slurm: SKIPPED (outside CI; run scripts/bootstrap as root to get slurm-wlm and munge)" >&2
  exit 77
}

case $mode in
  start)
    rm -f "$marker"
    if "$src/scripts/slurm-local" status >/dev/null 2>&1; then
      echo "sweep_slurm: a local Slurm is already up; using it and leaving it up" >&2
      exit 0
    fi
    "$src/scripts/slurm-local" start || unavailable "scripts/slurm-local start failed"
    touch "$marker"
    exit 0
    ;;
  stop)
    if [ -f "$marker" ]; then
      rm -f "$marker"
      exec "$src/scripts/slurm-local" stop
    fi
    exit 0
    ;;
  run) ;;
  *) echo "usage: $0 start|stop|run SOURCE_DIR BUILD_DIR [SPIKENERF]" >&2; exit 2 ;;
esac

exe=$4
eval "$("$src/scripts/slurm-local" env)"
export PATH=$PATH:/usr/sbin
"$src/scripts/slurm-local" status >/dev/null 2>&1 || unavailable "no local Slurm is up (the slurm_start fixture failed or was skipped)"
py=/usr/bin/python3
[ -x "$py" ] || py=python3

w=$bld/slurm_sweep
rm -rf "$w"
mkdir -p "$w/in"
step() { echo "== $*"; }
fail() { echo "sweep_slurm: FAIL: $*" >&2; exit 1; }

# The inputs next to the spec, named relative to it; every sweep runs from another folder (/),
# so only `paths_relative_to: spec` finds them.
"$exe" scene --name spheres --out "$w/in/data" --res 32 --train 8 --val 1 --test 1 >/dev/null 2>&1
cp "$src/workloads/models/tiny.safetensors" "$w/in/tiny.safetensors"
cat >"$w/in/spec.yaml" <<YAML
name: slurm_test
paths_relative_to: spec
scenes:
  - {name: spheres32, data: data, ann: tiny.safetensors}
split: test
views: "0"
crop: "12,12,8,8"
T: [8, 16, 32]
coding: [poisson, deterministic]
backend: [golden]
YAML
cd /

step "local reference: --jobs 1"
"$exe" sweep --spec "$w/in/spec.yaml" --out "$w/local" --jobs 1 --quiet

step "--dry-run script through sbatch --test-only"
"$exe" sweep --spec "$w/in/spec.yaml" --out "$w/dry" --slurm --dry-run --time 00:05:00 --partition local --array-max 2
sbatch --test-only "$w/dry/slurm/round-1.sbatch" || fail "sbatch --test-only rejected the --dry-run script"
[ -z "$(squeue -h -o %i)" ] || fail "--dry-run (or --test-only) queued a job"
# ... and --test-only does check: a partition this Slurm does not have is refused.
"$exe" sweep --spec "$w/in/spec.yaml" --out "$w/dry_bad" --slurm --dry-run --partition no_such_partition >/dev/null
if sbatch --test-only "$w/dry_bad/slurm/round-1.sbatch" 2>/dev/null; then
  fail "sbatch --test-only accepted a script for a partition that does not exist"
fi

step "the sweep as a Slurm array job, one task scancel'ed mid-point"
out=$w/slurm
"$exe" sweep --spec "$w/in/spec.yaml" --out "$out" --slurm --time 00:05:00
job=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["job_id"])' "$out/slurm/round-1.json")
[ -n "$job" ] || fail "no job id in $out/slurm/round-1.json"
# Kill the first task caught running a point: Slurm says RUNNING, the point's render log exists
# (the render has started) and the task's shard has no line yet.
mapfile -t keys < <("$py" -c 'import json,sys; [print(t[0]) for t in json.load(open(sys.argv[1]))["tasks"]]' "$out/slurm/round-1.json")
[ "${#keys[@]}" -eq 6 ] || fail "round 1 has ${#keys[@]} tasks (want 6, one point each)"
key_of() { echo "${keys[$1]}"; }
safe() { sed 's/[^A-Za-z0-9._-]/_/g' <<<"$1"; }
# The wait is bounded by time, not by a number of polls: on a loaded machine (CI runs this beside
# other tests, under ASan) a task may stay PENDING for a minute, and one squeue call may take a
# second. The loop ends early only when the job has left the queue with nothing caught.
killed=
seen_running=0
deadline=$((SECONDS + 300))
while [ "$SECONDS" -lt "$deadline" ]; do
  queued=$(squeue -h -r -j "$job" -o '%K %T' 2>/dev/null) || { sleep 0.2; continue; }
  if [ -z "$queued" ] && [ -z "$(squeue -h -j "$job" -o %i 2>/dev/null)" ]; then
    break
  fi
  for t in $(awk '$2 == "RUNNING" { print $1 }' <<<"$queued"); do
    seen_running=1
    if [ -e "$out/work/logs/$(safe "$(key_of "$t")").log" ] && [ ! -s "$out/shards/r1-t$t.jsonl" ]; then
      scancel "${job}_$t"
      killed=$t
      break 2
    fi
  done
  sleep 0.02
done
if [ -z "$killed" ]; then
  echo "sweep_slurm: after $((SECONDS - deadline + 300)) s: squeue for job $job:" >&2
  squeue -r -j "$job" -o '%i %T %M %R' >&2 || true
  sacct -j "$job" -n -o JobID,State,Elapsed 2>/dev/null >&2 || true
  ls -l "$out/work/logs" "$out/shards" >&2 2>/dev/null || true
  if [ "$seen_running" = 0 ]; then
    fail "no array task of job $job was RUNNING within 300 s (queue above)"
  fi
  fail "never caught an array task of job $job running a point (every point started and ended between two polls)"
fi
"$exe" sweep --status "$out" --wait --poll 0.3 --quiet
if [ -s "$out/shards/r1-t$killed.jsonl" ]; then
  # The point finished between the check and the signal: honest, but then nothing was lost.
  fail "task $killed finished its point before scancel reached it (a race; re-run the test)"
fi
status=$("$exe" sweep --status "$out")
echo "$status"
grep -q "ended with points missing: task $killed\|ended with failed points: task $killed" <<<"$status" ||
  fail "--status does not show task $killed as ended without its point"
set +e
collected=$("$exe" sweep --collect "$out")
rc=$?
set -e
echo "$collected"
[ "$rc" -eq 1 ] || fail "--collect exited $rc with a point lost (want 1)"
grep -q "5 done" <<<"$collected" || fail "--collect: want 5 of 6 points done"
grep -qF "$(key_of "$killed")" <<<"$collected" || fail "--collect does not name the killed task's point"

step "--resubmit runs only the lost point"
"$exe" sweep --resubmit "$out"
[ -f "$out/slurm/round-2.json" ] || fail "--resubmit wrote no round 2"
n2=$("$py" -c 'import json,sys; print(sum(len(t) for t in json.load(open(sys.argv[1]))["tasks"]))' "$out/slurm/round-2.json")
[ "$n2" -eq 1 ] || fail "round 2 has $n2 points (want the 1 lost point)"
"$exe" sweep --status "$out" --wait --poll 0.3 --quiet
"$exe" sweep --collect "$out" || fail "--collect after --resubmit is not complete"

step "merged Slurm results against the local --jobs 1 results"
for f in "$out"/shards/*.jsonl; do
  [ ! -s "$f" ] || [ "$(tail -c1 "$f" | od -An -c | tr -d ' ')" = '\n' ] || fail "$f ends in a partial line"
done
cmp=$("$exe" sweep --compare "$w/local" "$out") || { echo "$cmp"; fail "the Slurm results differ from --jobs 1"; }
echo "$cmp"
grep -q "^sweep --compare: 6 points in both" <<<"$cmp" || fail "want 6 points in both result files"
values=$(sed -n "s/.*in both, \([0-9]*\) deterministic values.*/\1/p" <<<"$cmp")
[ "${values:-0}" -ge 600 ] || fail "only ${values:-0} values compared for 6 points (a render report has well over 100)"
step "pass"
