#!/usr/bin/env bash
# Step rt_setup: the deployable `iiwa-mpc --rt enforce` starts (mlockall, malloc_no_trim, prefault
# stack/heap, cpu_affinity, sched_fifo, dma_latency all achieved; enforce refuses to start otherwise) and
# runs a short loop over FRI with iiwa-robot-sim on loopback; the report's rt.steps become
# summary.rt_setup {step: ok|failed|skipped}.
source "$HIL_TOOLS/steps/lib.sh"

cpu="$(last_cpu)"
report="$HIL_OUT/mpc.json"
port="${HIL_FRI_PORT:-30200}"
ip link set lo up 2>/dev/null || true
trap 'kill "${client_pid:-}" "${robot_pid:-}" 2>/dev/null || true' EXIT
start_fri_client "$HIL_OUT/mpc.log" --port "$port" --rt enforce --priority 80 --cpu "$cpu" --rate 100 --cycles 400 \
  --warmup-cycles 50 --max-deadline-miss-ratio 1 --connect-timeout 30 --report "$report"
"$HIL_BIN/iiwa-robot-sim" --client "127.0.0.1:$port" --rate 100 --duration 8 --rt off --quality-window 100 --timeout-cycles 20 \
  >"$HIL_OUT/robot.log" 2>&1 &
robot_pid=$!
rc=0
wait "$client_pid" || rc=$?
wait "$robot_pid" || true
cat "$HIL_OUT/mpc.log"
if [[ ! -s "$report" ]]; then
  write_result --argjson rc "$rc" '{summary: {rt_setup: {mode: "enforce", ok: false}}, exit_code: $rc}'
  fail "iiwa-mpc --rt enforce exited $rc without a report: $(tail -n 1 "$HIL_OUT/mpc.log")"
fi
jq --argjson rc "$rc" '{summary: {rt_setup: ({mode: .rt.mode, ok: .rt.ok, error: .rt.error}
      + {steps: (.rt.steps | map({key: .name, value: (if .achieved then "ok" elif .skipped then "skipped" else "failed" end)})
                 | from_entries)}
      + {details: (.rt.steps | map({key: .name, value: (.requested + " -> " + .detail)}) | from_entries)})},
    exit_code: $rc, status: .status, cycles: .cycles, page_faults: .page_faults, allocations: .allocations}' \
  "$report" >"$HIL_OUT/result.json"
jq -r '.rt.steps[] | "  \(.name): \(if .achieved then "ok" else "FAILED" end) (\(.requested); \(.detail))"' "$report"
# The loop's own health under emulation (0 ok or 5 degraded) is the fri step's business; here the set-up.
[[ "$rc" == 0 || "$rc" == 5 ]] || fail "iiwa-mpc --rt enforce exited $rc: $(jq -r '.rt.error // .status' "$report")"
[[ "$(json_get "$report" '.rt.ok')" == true ]] || fail "rt set-up not ok: $(jq -r .rt.error "$report")"
failed="$(jq -r '[.rt.steps[] | select(.achieved | not) | .name] | join(", ")' "$report")"
[[ -z "$failed" ]] || fail "rt set-up steps not achieved: $failed"
