#!/usr/bin/env bash
# Step rt_setup: `iiwa-mpc --rt enforce` starts (mlockall, malloc_no_trim, prefault stack/heap,
# cpu_affinity, sched_fifo, dma_latency all achieved; enforce refuses to start otherwise) and runs a
# short in-process loop; the report's rt.steps become summary.rt_setup {step: ok|failed|skipped}.
source "$HIL_TOOLS/steps/lib.sh"

cpu="$(last_cpu)"
report="$HIL_OUT/mpc.json"
rc=0
run_logged 60 "$HIL_OUT/mpc.log" "$HIL_BIN/iiwa-mpc" --transport sim --rt enforce --priority 80 --cpu "$cpu" \
  --rate 100 --cycles 200 --warmup-cycles 50 --max-deadline-miss-ratio 1 --report "$report" || rc=$?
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
[[ "$rc" == 0 ]] || fail "iiwa-mpc --rt enforce exited $rc: $(jq -r '.rt.error // .status' "$report")"
[[ "$(json_get "$report" '.rt.ok')" == true ]] || fail "rt set-up not ok: $(jq -r .rt.error "$report")"
failed="$(jq -r '[.rt.steps[] | select(.achieved | not) | .name] | join(", ")' "$report")"
[[ -z "$failed" ]] || fail "rt set-up steps not achieved: $failed"
