#!/usr/bin/env bash
# Step fri: iiwa-mpc (FRI client, --rt enforce, last CPU) and iiwa-robot-sim (the KUKA side, --rt enforce,
# CPU 0) over UDP on loopback, at the rate and horizon the tcg_slowdown step chose (else 40 Hz, N=10:
# steps/lib.sh loop_rate_horizon), for HIL_FRI_SECONDS
# (default 8; the client's run). Passes when: both exit 0, the client's status is ok, the session reached
# COMMANDING_ACTIVE, no message lost, malformed, out of order or duplicated, and every arrival after a
# whole half cycle of commanding (client log: COMMANDING_ACTIVE in every cycle of [t - 1 s, t]; at least
# 2) is within 5 mm of its target (the bound tests/apps uses over FRI on the host; see common.hpp).
source "$HIL_TOOLS/steps/lib.sh"

loop_rate_horizon
rate="$LOOP_RATE" horizon="$LOOP_HORIZON"
seconds="${HIL_FRI_SECONDS:-8}"
port="${HIL_FRI_PORT:-30200}"
cpu="$(last_cpu)"
robot_cpu=0
(( cpu > 0 )) || robot_cpu=-1
half_cycle=1.0
bound_mm=5.0

ip link set lo up 2>/dev/null || true
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT

# Client first: it binds the port and waits for the robot's monitoring messages.
start_fri_client "$HIL_OUT/client.log" --port "$port" --rate "$rate" --horizon "$horizon" --duration "$seconds" \
  "${mpc_args[@]}" --rt enforce --priority 80 --cpu "$cpu" --connect-timeout 30 \
  --report "$HIL_OUT/client.json" --log "$HIL_OUT/client.csv"
client=$client_pid
pids+=("$client")
# The robot outlives the client (start-up, the init solve, then it sees the commands stop). Its session
# judges the quality over 1 s of cycles (at least 100; 400 at 1 kHz in tests/apps) and times out after
# 20 silent cycles, as tests/apps does on the host VM: an emulated guest stalls for tens of ms.
window=$(( rate < 100 ? 100 : (rate > 1000 ? 1000 : rate) ))
"$HIL_BIN/iiwa-robot-sim" --client "127.0.0.1:$port" --rate "$rate" --duration "$(( seconds + 4 ))" \
  --plant "${HIL_PLANT:-ideal}" --rt enforce --priority 80 --cpu "$robot_cpu" --quality-window "$window" --timeout-cycles 20 \
  --report "$HIL_OUT/robot.json" >"$HIL_OUT/robot.log" 2>&1 &
robot=$!
pids+=("$robot")
crc=0; wait "$client" || crc=$?
rrc=0; wait "$robot" || rrc=$?
pids=()
sed 's/^/client: /' "$HIL_OUT/client.log"
sed 's/^/robot:  /' "$HIL_OUT/robot.log"
[[ -s "$HIL_OUT/client.json" ]] || fail "iiwa-mpc exited $crc without a report: $(tail -n 1 "$HIL_OUT/client.log")"
[[ -s "$HIL_OUT/robot.json" ]] || fail "iiwa-robot-sim exited $rrc without a report: $(tail -n 1 "$HIL_OUT/robot.log")"

# Which arrivals followed a whole half cycle of COMMANDING_ACTIVE (4; the client's per-cycle log).
judged_arrivals "$HIL_OUT/client.json" "$HIL_OUT/client.csv" 4 "$half_cycle" >"$HIL_OUT/judged.txt" 2>"$HIL_OUT/active.txt"
reached=false
[[ "$(cat "$HIL_OUT/active.txt")" == reached ]] && reached=true
judged="$(jq -R -s 'split("\n") | map(select(length > 0) | tonumber)' "$HIL_OUT/judged.txt")"

jq --argjson judged "$judged" --argjson reached "$reached" --argjson crc "$crc" --argjson rrc "$rrc" \
   --argjson bound "$bound_mm" --arg seconds "$seconds" --arg by "$LOOP_CHOSEN_BY" --slurpfile robot "$HIL_OUT/robot.json" \
   --arg plant "${HIL_PLANT:-ideal}" --arg mpc_args "${HIL_MPC_ARGS:-}" '
  ($robot[0]) as $r |
  [.arrivals | to_entries[] | .value + {judged: (.key as $k | $judged | index($k) != null)}] as $arr |
  ([$arr[] | select(.judged) | .ee_error_mm] | max) as $worst |
  {summary: {fri: {
     rate_hz: .rate_hz, horizon: .horizon, rate_chosen_by: $by, duration_s: ($seconds | tonumber), status: .status,
     plant: $plant, mpc_args: $mpc_args, robot_plant: ($r.plant // null),
     reached_commanding_active: $reached, final_state: .session.final_state,
     messages: (.messages | {sent, received, lost, malformed, late, out_of_order, duplicate, foreign, send_errors}),
     commanded_cycles, fresh_cycles, deadline_misses, fallback_ticks,
     connection_losses: .session.connection_losses,
     arrivals: $arr, arrivals_judged: ($judged | length), max_judged_ee_error_mm: $worst, ee_error_bound_mm: $bound,
     wakeup_us: .wakeup_us, compute_us: .compute_us,
     robot: ($r | {cycles, commands_received, torque_commands_applied, timeouts, safe_hold_entered, quality_drops,
                   bad_cycles, rejected, final_state, send_errors, wakeup_us}),
     exit_codes: {client: $crc, robot: $rrc}}}}' "$HIL_OUT/client.json" >"$HIL_OUT/result.json" ||
  fail "cannot summarise the reports"
jq -r '.summary.fri | "messages \(.messages | tostring)\nreached COMMANDING_ACTIVE: \(.reached_commanding_active); arrivals (mm): \([.arrivals[] | "\(.target)@\(.t * 1000 | round / 1000)s \(.ee_error_mm * 100 | round / 100)\(if .judged then "" else " (not judged)" end)"] | join(", "))"' "$HIL_OUT/result.json"

expect_exit iiwa-mpc "$crc" iiwa-robot-sim "$rrc"
[[ "$(jq -r .status "$HIL_OUT/client.json")" == ok ]] || problems+=("client status $(jq -r .status "$HIL_OUT/client.json")")
if [[ "$reached" != true ]]; then
  problems+=("the session never reached COMMANDING_ACTIVE ($(jq -r --slurpfile c "$HIL_OUT/client.json" '"robot: \(.bad_cycles) of \(.cycles) cycles without a timely answer, final quality \(.final_quality); client: \($c[0].deadline_misses) deadline misses in \($c[0].cycles) cycles, tick p50/p99 \($c[0].compute_us.p50 | round)/\($c[0].compute_us.p99 | round) us at \($c[0].rate_hz) Hz: the emulator is too slow or too noisy for this rate"' "$HIL_OUT/robot.json"))")
fi
for k in lost malformed out_of_order duplicate; do
  v="$(json_get "$HIL_OUT/client.json" ".messages.$k")"
  [[ "$v" == 0 ]] || problems+=("$v messages $k")
done
check_arrivals fri "$bound_mm"
fail_on_problems
