#!/usr/bin/env bash
# Step tcg_slowdown: how much slower our MPC tick runs here than on the host (qemu TCG emulates every
# instruction), and the loop rate and horizon the later steps use here.
#   The tick: iiwa-mpc-bringup --transport sim (in-process arm, pick-and-place, the task's horizon, one FDDP
#   iteration per tick, no time budget) at 100 Hz for 400 cycles; the SAME command and binary ran on the
#   host before the VM started (`tcg_slowdown.sh --reference FILE` there), its report in
#   $HIL_HOST_REF/tick.json. Factor = median compute time here / median on the host.
#   The choice: at the task's horizon, the highest robot rate (1000, 500, 250, 200, 100, 50, 40 Hz: whole-ms
#   FRI send periods not longer than the OCP's node, 30 ms) whose period
#   holds MARGIN (2.5) times the tick's median measured here; only if no rate fits, shorter horizons
#   (20, 15, 10 nodes; the tick scales linearly with N). The margin: the robot judges an answer later
#   than 80 % of its period as bad (and needs <= 5 % bad cycles to start commanding), so the median tick
#   may take half of that, the other half is left to the wake-up, the I/O and the emulator's stalls.
#   The median, not the p99: under TCG on a shared host the tail is the host preempting qemu's vCPU
#   threads (p99 5-10x the median here), not the tick's cost. The p99 is reported, and the fri step
#   then shows whether the session holds (nothing lost, tracking).
#   Timings here are functional evidence, not RT performance.
set -euo pipefail

tick() {  # tick BIN_DIR REPORT LOG
  local cpu=$(( $(nproc --all) - 1 ))
  timeout 120 "$1/iiwa-mpc-bringup" --transport sim --rt warn --priority 80 --cpu "$cpu" --rate 100 --iteration-cutoff-us 0 --max-deadline-miss-ratio 1 \
    --cycles 400 --warmup-cycles 100 --report "$2" >"$3" 2>&1
}

if [[ "${1:-}" == --reference ]]; then  # on the host: tcg_slowdown.sh --reference REPORT BIN_DIR
  [[ $# -eq 3 ]] || { echo "usage: $0 --reference REPORT BIN_DIR" >&2; exit 2; }
  tick "$3" "$2" "$2.log" || { echo "tcg_slowdown: the host tick run failed: $(tail -n 3 "$2.log")" >&2; exit 1; }
  exit 0
fi

source "$HIL_TOOLS/steps/lib.sh"
report="$HIL_OUT/tick.json"
tick "$HIL_BIN" "$report" "$HIL_OUT/tick.log" || fail "iiwa-mpc-bringup tick run failed: $(tail -n 2 "$HIL_OUT/tick.log")"
p50="$(json_get "$report" .compute_us.p50)"
p99="$(json_get "$report" .compute_us.p99)"
n0="$(json_get "$report" .horizon)"
host_ref="${HIL_HOST_REF:-}/tick.json"
host_p50=null
factor=null
if [[ -s "$host_ref" ]]; then
  host_p50="$(json_get "$host_ref" .compute_us.p50)"
  factor="$(awk -v a="$p50" -v b="$host_p50" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "null" }')"
fi

margin=2.5
choice="$(awk -v p50="$p50" -v n0="$n0" -v margin="$margin" 'BEGIN {
  split("1000 500 250 200 100 50 40", rates); split("20 15 10", shorter)
  hs[1] = n0; k = 1; for (i = 1; i <= 3; ++i) if (shorter[i] < n0) hs[++k] = shorter[i]
  for (h = 1; h <= k; ++h) for (r = 1; r <= 7; ++r) {
    est = p50 * hs[h] / n0
    if (margin * est <= 1e6 / rates[r]) { printf "%d %d %.1f", rates[r], hs[h], est; exit }
  }
  print "none" }')"
chosen_by=measurement
if [[ -n "${HIL_LOOP_RATE:-}" && -n "${HIL_LOOP_HORIZON:-}" ]]; then  # a developer's experiment, recorded as such
  choice="$HIL_LOOP_RATE $HIL_LOOP_HORIZON $(awk -v p50="$p50" -v n0="$n0" -v n="$HIL_LOOP_HORIZON" 'BEGIN { printf "%.1f", p50 * n / n0 }')"
  chosen_by=override
fi
if [[ "$choice" == none ]]; then
  write_result --argjson f "$factor" --argjson p50 "$p50" '{summary: {tcg_slowdown: $f, tick: {guest_compute_p50_us: $p50}}}'
  fail "tick median $p50 us at N=$n0 (slowdown x$factor): even 40 Hz with 10 nodes does not fit 1/$margin of the period"
fi
read -r rate horizon est <<<"$choice"
plan_set HIL_RATE "$rate"
plan_set HIL_HORIZON "$horizon"
write_result --argjson f "$factor" --argjson p50 "$p50" --argjson p99 "$p99" --argjson hp50 "$host_p50" \
  --argjson n0 "$n0" --argjson rate "$rate" --argjson h "$horizon" --argjson est "$est" \
  --argjson misses "$(json_get "$report" .deadline_misses)" --argjson margin "$margin" --arg by "$chosen_by" \
  '{summary: {tcg_slowdown: $f,
     tick: {guest_compute_p50_us: $p50, guest_compute_p99_us: $p99, host_compute_p50_us: $hp50, horizon: $n0,
            guest_deadline_misses_at_100hz: $misses,
            command: "iiwa-mpc-bringup --transport sim --rate 100 --iteration-cutoff-us 0 --max-deadline-miss-ratio 1 --cycles 400 --warmup-cycles 100"},
     guest_loop: {rate_hz: $rate, horizon: $h, estimated_tick_p50_us: $est, margin: $margin, chosen_by: $by,
                  rule: "highest rate whose period >= margin x tick median scaled to N (task horizon first, then 20/15/10 nodes)"}}}'
echo "tick here p50 $p50 us p99 $p99 us (N=$n0), host p50 $host_p50 us: slowdown x$factor -> loop at $rate Hz, N=$horizon"
