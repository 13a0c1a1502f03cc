#!/usr/bin/env bash
# run-plan.sh: the HIL test plan. Runs inside the VM (the initramfs's /init calls it), or directly on
# a real PREEMPT_RT host with vcan (needs bash, jq, can-utils, rt-tests, root):
#   sudo tools/hil/run-plan.sh --bin build/bin --out results/hil-host
#
# The plan is the list PLAN below: "name timeout_s" per step, run in order; step `name` is the script
# steps/<name>.sh (contract in steps/lib.sh). Every step runs in its own process group under its
# timeout (then it is killed, children included), whatever the earlier steps did; a step that needs an
# earlier one's result says so itself. Per step: OUT/steps/<name>/ with the step's files, log.txt,
# result.json and status.json {step, ok, exit_code, timed_out, reason, seconds}. At the end
# OUT/summary.json: every step's result "summary" object merged into the top level, plus
# steps {name: status} and status "ok" | "failed" (failed_steps). Exit 0 iff every step passed.
#
# Options: --bin DIR (the static binaries), --out DIR (results), --host-ref DIR (what the host measured
# for a VM: sha256.txt, tick.json; optional), --steps a,b,c (a subset, in plan order), --extra-step
# FILE[:TIMEOUT] (one more step script, run after the plan; repeatable), --sync DIR (copy each
# finished step's folder and the summary there: the VM's 9p share).
set -uo pipefail

PLAN=(
  "kernel 30"
  "binaries 60"
  "rt_setup 90"
  "vcan_fd 60"
  "tcg_slowdown 150"
  "fri 150"
  "jitter 240"
  "can 150"
  "fri_iiwa 150"
  "can_iiwa 150"
  "can_panda 150"
  "can_ur5 150"
  "watchdog_test 120"
  "drive_loss_test 120"
  "can_conformance 120"
  "wcet 300"
)

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bin="" out="" host_ref="" only="" sync=""
extra=()
die() { echo "run-plan: $*" >&2; exit 2; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) bin="${2:-}"; shift 2 ;;
    --out) out="${2:-}"; shift 2 ;;
    --host-ref) host_ref="${2:-}"; shift 2 ;;
    --steps) only="${2:-}"; shift 2 ;;
    --extra-step) extra+=("${2:-}"); shift 2 ;;
    --sync) sync="${2:-}"; shift 2 ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
[[ -n "$bin" && -d "$bin" ]] || die "--bin DIR required (the folder with iiwa-mpc and iiwa-robot-sim)"
[[ -n "$out" ]] || die "--out DIR required"
command -v jq >/dev/null || die "jq not found (apt-get install jq)"
bin="$(cd "$bin" && pwd)"
mkdir -p "$out/steps" || die "cannot create $out"
out="$(cd "$out" && pwd)"
[[ -z "$host_ref" ]] || host_ref="$(cd "$host_ref" && pwd)"

# The steps to run: "name timeout script".
todo=()
for entry in "${PLAN[@]}"; do
  read -r name t <<<"$entry"
  [[ -z "$only" || ",$only," == *",$name,"* ]] && todo+=("$name $t $here/steps/$name.sh")
done
for e in "${extra[@]}"; do
  f="${e%%:*}"; t=120
  [[ "$e" == *:* ]] && t="${e##*:}"
  [[ -f "$f" ]] || die "--extra-step $f: no such file"
  todo+=("$(basename "$f" .sh) $t $(cd "$(dirname "$f")" && pwd)/$(basename "$f")")
done
if [[ -n "$only" ]]; then
  for s in ${only//,/ }; do
    found=0
    for e in "${todo[@]}"; do [[ "${e%% *}" == "$s" ]] && found=1; done
    (( found )) || die "--steps: no step '$s' in the plan (${PLAN[*]%% *})"
  done
fi

plan_env="$out/plan.env"
: >"$plan_env"
# Settings the host passes to the steps (run.sh: the HIL_* variables of its environment).
[[ -n "$host_ref" && -s "$host_ref/settings.env" ]] && cp "$host_ref/settings.env" "$plan_env"
export HIL_BIN="$bin" HIL_TOOLS="$here" HIL_HOST_REF="$host_ref" HIL_PLAN_ENV="$plan_env"
export HIL_TASKS="$(cd "$here/../../robot/tasks" 2>/dev/null && pwd)"  # the task files (the VM: /hil/robot/tasks)

# run_step NAME TIMEOUT SCRIPT: the step in its own process group, killed at its timeout.
run_step() {
  local name="$1" t="$2" script="$3" dir="$out/steps/$1"
  rm -rf "$dir"
  mkdir -p "$dir"
  echo "HIL-STEP $name start (timeout ${t} s)"
  local start end rc=0 timed_out=false
  start=$(date +%s)
  set -m
  ( set -a; source "$plan_env"; set +a; export HIL_OUT="$dir"; exec bash "$script" ) >"$dir/log.txt" 2>&1 &
  local pid=$!
  set +m
  (
    for ((i = 0; i < t; i++)); do sleep 1; kill -0 "$pid" 2>/dev/null || exit 0; done
    echo timeout >"$dir/.timed_out"
    kill -TERM -- "-$pid" 2>/dev/null; sleep 3; kill -KILL -- "-$pid" 2>/dev/null
  ) &
  local watchdog=$!
  wait "$pid" || rc=$?
  kill "$watchdog" 2>/dev/null; wait "$watchdog" 2>/dev/null
  kill -KILL -- "-$pid" 2>/dev/null  # whatever the step left running
  end=$(date +%s)
  local reason=""
  if [[ -f "$dir/.timed_out" ]]; then
    timed_out=true
    reason="timed out after ${t} s"
    rm -f "$dir/.timed_out"
  elif [[ "$rc" != 0 ]]; then
    reason="$(cat "$dir/reason" 2>/dev/null || true)"
    [[ -n "$reason" ]] || reason="exit code $rc: $(tail -n 1 "$dir/log.txt")"
  fi
  if [[ ! -s "$dir/result.json" ]] || ! jq -e 'type == "object"' "$dir/result.json" >/dev/null 2>&1; then
    [[ "$rc" != 0 ]] || { rc=1; reason="the step wrote no result.json object"; }
    echo '{}' >"$dir/result.json"
  fi
  local ok=false
  [[ "$rc" == 0 ]] && ok=true
  jq -n --arg s "$name" --argjson ok "$ok" --argjson rc "$rc" --argjson to "$timed_out" --arg r "$reason" \
    --argjson sec $((end - start)) '{step: $s, ok: $ok, exit_code: $rc, timed_out: $to, reason: $r, seconds: $sec}' \
    >"$dir/status.json"
  if [[ "$ok" == true ]]; then
    echo "HIL-STEP $name ok ($((end - start)) s)"
  else
    echo "HIL-STEP $name FAILED ($((end - start)) s): $reason"
    tail -n 15 "$dir/log.txt" | sed "s/^/  $name| /"
  fi
  [[ -z "$sync" ]] || { mkdir -p "$sync/steps"; rm -rf "$sync/steps/$name"; cp -r "$dir" "$sync/steps/"; }
}

names=()
for entry in "${todo[@]}"; do
  read -r name t script <<<"$entry"
  names+=("$name")
  run_step "$name" "$t" "$script"
done

# summary.json: the steps' summary objects merged (plan order), their statuses, the verdict.
for n in "${names[@]}"; do
  jq -c --slurpfile st "$out/steps/$n/status.json" '{summary: (.summary // {}), status: $st[0]}' "$out/steps/$n/result.json"
done | jq -s '
  (map(.summary) | add // {}) as $merged |
  [.[] | .status | select(.ok | not) | .step] as $failed |
  $merged + {steps: (map({key: .status.step, value: .status}) | from_entries),
             failed_steps: $failed, status: (if ($failed | length) == 0 then "ok" else "failed" end)}' \
  >"$out/summary.json"
[[ -z "$sync" ]] || cp "$out/summary.json" "$out/plan.env" "$sync/"
status="$(jq -r .status "$out/summary.json")"
echo "HIL-PLAN status=$status failed=[$(jq -r '.failed_steps | join(",")' "$out/summary.json")]"
[[ "$status" == ok ]]
