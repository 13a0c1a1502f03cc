#!/usr/bin/env bash
# Step watchdog_test: the controller dies. iiwa-drive-sim and iiwa-mpc --transport can run as in the can
# step; once the loop commands, iiwa-mpc is killed with SIGKILL (no shutdown). Every drive's watchdog
# (0x2000 = HIL_CAN_WATCHDOG periods without SYNC or command) must trip and start its quick stop (the
# damped stop of FAULT_REACTION_ACTIVE, then FAULT) within 5 cycles of the last command, and every drive
# must send an EMCY. Measured twice: by each drive (time from its last accepted command to the trip, in
# its 0x1006 periods) and on the bus (candump: the last command frame to each node's EMCY, in periods).
source "$HIL_TOOLS/steps/lib.sh"
source "$HIL_TOOLS/steps/can_lib.sh"

limit_cycles=5
# One attempt: the bus runs, the controller is killed once it commands. An emulated guest can stall for
# longer than the watchdog's 3 periods before the kill; the drives then (rightly) trip while the
# controller is still alive, and the attempt measures nothing: it is repeated (at most 3 attempts,
# each counted in the summary). On a real RT host the first attempt is the test.
attempt() {
  can_setup
  can_dump_start
  can_drive_sim 120
  can_mpc 120
  if ! wait_commanding_quietly 100 60; then
    kill -KILL "$mpc_pid" 2>/dev/null || true
    wait "$mpc_pid" 2>/dev/null || true
    kill -TERM "$sim_pid" 2>/dev/null || true
    wait "$sim_pid" 2>/dev/null || true
    can_dump_stop
    return 1
  fi
  kill -KILL "$mpc_pid"
  wait "$mpc_pid" 2>/dev/null || true
  sleep 1
  kill -TERM "$sim_pid" 2>/dev/null || true
  src=0; wait "$sim_pid" || src=$?
  can_dump_stop
  return 0
}
# can_wait_commanding without failing the step: false when the controller ended first.
wait_commanding_quietly() {
  local n="$1" t="$2" i
  for ((i = 0; i < t * 10; i++)); do
    (( $(grep -c " 200##.\{9\}0F00" "$HIL_OUT/candump.log" 2>/dev/null || true) >= n )) && return 0
    kill -0 "$mpc_pid" 2>/dev/null || return 1
    sleep 0.1
  done
  return 1
}
attempts=0 premature=()
src=0
for attempts in 1 2 3; do
  if attempt; then break; fi
  premature+=("attempt $attempts: $(tail -n 1 "$HIL_OUT/mpc.log")")
  echo "attempt $attempts: the controller stopped before it was killed ($(tail -n 1 "$HIL_OUT/mpc.log")); again"
  cp "$HIL_OUT/mpc.log" "$HIL_OUT/mpc.attempt$attempts.log"
  (( attempts < 3 )) || fail "3 attempts: the bus never ran long enough to kill the controller (${premature[*]})"
done
sed 's/^/drives: /' "$HIL_OUT/drives.log"
[[ -s "$HIL_OUT/drives.json" ]] || fail "iiwa-drive-sim exited $src without a report: $(tail -n 1 "$HIL_OUT/drives.log")"

last_cmd="$(can_times '^200##' | tail -n 1)"
[[ -n "$last_cmd" ]] || fail "no command frame on the bus"
emcy="$(for n in 1 2 3 4 5 6 7; do
  t="$(can_times "^08${n}#" | awk -v l="$last_cmd" '$1 > l' | head -n 1)"
  jq -n --argjson n "$n" --arg t "$t" --arg l "$last_cmd" --argjson p "$period_ms" \
    '{node: $n, emcy_after_cycles: (if $t == "" then null else ((($t | tonumber) - ($l | tonumber)) * 1000 / $p) end)}'
done | jq -s .)"
jq --argjson emcy "$emcy" --argjson limit "$limit_cycles" --argjson src "$src" '
  [.drives[] as $d | ($emcy[] | select(.node == $d.node)) as $e |
   {joint: $d.joint, node: $d.node, state: $d.state, watchdog_trips: $d.watchdog_trips,
    quick_stop_cycles: $d.watchdog_since_command_cycles, emcy_after_cycles: $e.emcy_after_cycles,
    error_code: $d.error_code, first_stop: $d.first_stop}] as $per |
  ([$per[] | .quick_stop_cycles // 1e9] | max) as $qs |
  ([$per[] | .emcy_after_cycles // 1e9] | max) as $em |
  {summary: {watchdog_test: {
     ok: ($qs <= $limit and $em <= $limit and ([$per[] | .watchdog_trips == 1 and
          (.state == "FAULT" or .state == "FAULT_REACTION_ACTIVE")] | all)),
     quick_stop_cycles_max: $qs, emcy_after_cycles_max: $em, limit_cycles: $limit,
     watchdog_cycles: '"$watchdog"', rate_hz: .rate_hz, attempts: '"$attempts"', drives: $per, drive_sim_exit: $src}}}' \
  "$HIL_OUT/drives.json" >"$HIL_OUT/result.json" || fail "cannot summarise the drive report"
jq -r '.summary.watchdog_test | "quick stop after \(.quick_stop_cycles_max) cycles (drives), EMCY after \(.emcy_after_cycles_max) cycles (candump), limit \(.limit_cycles)"' "$HIL_OUT/result.json"
[[ "$(jq -r .summary.watchdog_test.ok "$HIL_OUT/result.json")" == true ]] ||
  fail "not every drive quick-stopped with an EMCY within $limit_cycles cycles: $(jq -c '.summary.watchdog_test.drives' "$HIL_OUT/result.json")"
