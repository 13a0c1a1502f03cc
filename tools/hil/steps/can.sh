#!/usr/bin/env bash
# Step can: iiwa-mpc --transport can (the bus master) and iiwa-drive-sim (the robot's CiA 402 drives, seven
# for the iiwa, around the simulated arm) as two processes over a CAN FD vcan, both --rt enforce, for HIL_CAN_SECONDS (default 5;
# the controller's run). Half-way, malformed frames are injected with cansend (an unknown id, a 29-bit
# id, feedback from node 8 that does not exist, short feedback from node 1, a short EMCY, a short command
# PDO). Passes when: both exit 0; the controller's status is ok; 0 frames lost; the injected frames are
# counted (unknown_id >= 2, unknown_node >= 1, malformed >= 2, every drive: malformed == 1) and nothing
# else happened (no stop, no watchdog trip, every drive shut down cleanly: READY_TO_SWITCH_ON); the
# counters agree between the two reports (every drive received every command and SYNC the master sent;
# the feedback the drives sent = received + late); the arm tracks the task (every arrival after a whole
# half cycle of operational commanding within 5 mm, at least 2); the computed bus load is within the
# budget; every line of the controller's bus log is a line of candump's log of the same bus (the same
# frames in can-utils' format, timestamps aside); both programs ran the same robot with one drive per
# joint (the master's node count = the drives iiwa-drive-sim reports = the robot's joints).
source "$HIL_TOOLS/steps/lib.sh"
source "$HIL_TOOLS/steps/can_lib.sh"

seconds="${HIL_CAN_SECONDS:-5}"
bound_mm=5.0
half_cycle=1.0
can_setup
can_dump_start
can_drive_sim "$(( seconds + 30 ))"
can_mpc "$seconds"
can_wait_commanding 100 60
sleep "$(awk -v s="$seconds" 'BEGIN {print s / 2}')"
inject=(
  "123#DEADBEEF"
  "12345678#00"
  "188##1$(printf '%024d' 0)"
  "181##10102"
  "082#0102"
  "200##10102"
)
for f in "${inject[@]}"; do cansend "$can_dev" "$f" || fail "cansend $can_dev $f failed"; done
printf '%s\n' "${inject[@]}" >"$HIL_OUT/injected.txt"
can_finish 0.5
[[ -s "$HIL_OUT/mpc.json" ]] || fail "iiwa-mpc exited $mrc without a report: $(tail -n 1 "$HIL_OUT/mpc.log")"
[[ -s "$HIL_OUT/drives.json" ]] || fail "iiwa-drive-sim exited $src without a report: $(tail -n 1 "$HIL_OUT/drives.log")"

# Arrivals judged: a whole half cycle of operational commanding (session_state 3) before them.
judged_arrivals "$HIL_OUT/mpc.json" "$HIL_OUT/mpc.csv" 3 "$half_cycle" >"$HIL_OUT/judged.txt" 2>/dev/null
judged="$(jq -R -s 'split("\n") | map(select(length > 0) | tonumber)' "$HIL_OUT/judged.txt")"

# The controller's bus log against candump's: every line (frame) of ours is one of candump's.
awk '{print $3}' "$HIL_OUT/bus.log" | sort >"$HIL_OUT/ours.txt"
awk '{print $3}' "$HIL_OUT/candump.log" | sort >"$HIL_OUT/candump_frames.txt"
# (busybox has no comm: a multiset difference in awk; each of our lines must match one of candump's)
missing="$(awk 'FNR == NR { have[$0]++; next } { if (have[$0] > 0) have[$0]--; else n++ } END { print n + 0 }' \
  "$HIL_OUT/candump_frames.txt" "$HIL_OUT/ours.txt")"
log_lines="$(wc -l <"$HIL_OUT/bus.log")"
format_ok=true
grep -qvE '^\([0-9]{10}\.[0-9]{6}\) [a-z0-9]+ ([0-9A-F]{3}|[0-9A-F]{8})(#|##[0-9A-F])[0-9A-F]*$' "$HIL_OUT/bus.log" && format_ok=false

jq --argjson judged "$judged" --argjson mrc "$mrc" --argjson src "$src" --argjson bound "$bound_mm" \
   --argjson missing "$missing" --argjson lines "$log_lines" --argjson fmt "$format_ok" --arg seconds "$seconds" \
   --arg chosen "$chosen_by" --arg plant "${HIL_PLANT:-ideal}" --arg mpc_args "${HIL_MPC_ARGS:-}" \
   --slurpfile d "$HIL_OUT/drives.json" '
  ($d[0]) as $drv | .can as $c |
  [.arrivals | to_entries[] | .value + {judged: (.key as $k | $judged | index($k) != null)}] as $arr |
  ([$arr[] | select(.judged) | .ee_error_mm] | max) as $worst |
  ([$drv.drives[] | .feedback_sent] | add) as $fb_sent |
  {summary: {can: {
     rate_hz: .rate_hz, horizon: .horizon, controller: .controller, chosen_by: $chosen, duration_s: ($seconds | tonumber),
     plant: $plant, mpc_args: $mpc_args, robot: .robot, drive_sim_robot: $drv.robot, node_count: $c.node_count,
     drive_sim_drives: ($drv.drives | length),
     status: .status, status_reasons: .status_reasons,
     frames_sent: $c.frames_sent, frames_received: $c.frames_received, lost: $c.lost, late: $c.late,
     malformed: $c.malformed, unknown_id: $c.unknown_id, unknown_node: $c.unknown_node, foreign: $c.foreign,
     error_frames: $c.error_frames, bus_load_percent: $c.bus_load_percent, bus_load_budget_percent: $c.bus_load_budget_percent,
     quantisation: $c.quantisation, stop: $c.stop, sync_sent: $c.sync_sent, commands_sent: $c.commands_sent,
     watchdog_cycles: $c.watchdog_cycles, feedback_timeout_cycles: $c.feedback_timeout_cycles,
     heartbeat_ms: $c.heartbeat_ms, heartbeat_timeout_ms: $c.heartbeat_timeout_ms, allocations: .allocations,
     feedback_received: $c.feedback_received, feedback_sent_by_drives: $fb_sent,
     counters_consistent: (([$drv.drives[] | (.commands_received == $c.commands_sent and .syncs_received == $c.sync_sent)] | all)
                           and ($fb_sent == $c.feedback_received + $c.late + $c.lost)),
     drives: [.drives[] as $m | ($drv.drives[] | select(.node == $m.node)) as $s |
              {joint: $m.joint, node: $m.node, state: $m.state, emcy: $m.emcy, faults: $m.faults,
               drive_state: $s.state, watchdog_trips: $s.watchdog_trips, commands_received: $s.commands_received,
               malformed: $s.malformed, late_commands: $s.late_commands}],
     arrivals: $arr, arrivals_judged: ($judged | length), max_judged_ee_error_mm: $worst, ee_error_bound_mm: $bound,
     deadline_misses: .deadline_misses, compute_us: .compute_us, wakeup_us: .wakeup_us,
     bus_log: {lines: $lines, not_in_candump: $missing, format_ok: $fmt},
     exit_codes: {mpc: $mrc, drive_sim: $src}}}}' "$HIL_OUT/mpc.json" >"$HIL_OUT/result.json" ||
  fail "cannot summarise the reports"
jq -r '.summary.can | "frames sent \(.frames_sent) received \(.frames_received) lost \(.lost) late \(.late) malformed \(.malformed) unknown_id \(.unknown_id) unknown_node \(.unknown_node); bus load \(.bus_load_percent) % (budget \(.bus_load_budget_percent) %); counters consistent \(.counters_consistent); arrivals judged \(.arrivals_judged), worst \(.max_judged_ee_error_mm) mm"' "$HIL_OUT/result.json"

expect_exit iiwa-mpc "$mrc" iiwa-drive-sim "$src"
r() { jq -r "$1" "$HIL_OUT/result.json"; }
[[ "$(r .summary.can.status)" == ok ]] || problems+=("controller status $(r .summary.can.status)")
[[ "$(r .summary.can.lost)" == 0 ]] || problems+=("$(r .summary.can.lost) frames lost")
[[ "$(r .summary.can.stop)" == null ]] || problems+=("the master stopped the bus: $(r .summary.can.stop)")
[[ "$(r .summary.can.counters_consistent)" == true ]] || problems+=("the two reports' counters disagree")
[[ "$(r .summary.can.robot)" == "$(r .summary.can.drive_sim_robot)" && "$(r .summary.can.node_count)" == "$(r .summary.can.drive_sim_drives)" &&
   "$(r '.summary.can.drives | length')" == "$(r .summary.can.node_count)" ]] ||
  problems+=("robot $(r .summary.can.robot) with $(r .summary.can.node_count) nodes, the drive sim's $(r .summary.can.drive_sim_robot) with $(r .summary.can.drive_sim_drives)")
(( $(r .summary.can.unknown_id) >= 2 && $(r .summary.can.unknown_node) >= 1 && $(r .summary.can.malformed) >= 2 )) ||
  problems+=("the injected frames were not all counted (unknown_id $(r .summary.can.unknown_id), unknown_node $(r .summary.can.unknown_node), malformed $(r .summary.can.malformed))")
bad_drives="$(r '[.summary.can.drives[] | select(.watchdog_trips != 0 or .malformed != 1 or .drive_state != "READY_TO_SWITCH_ON") | .joint] | join(",")')"
[[ -z "$bad_drives" ]] || problems+=("drives with a watchdog trip, a miscounted injected frame or no clean shutdown: $bad_drives")
check_arrivals can "$bound_mm"
awk -v l="$(r .summary.can.bus_load_percent)" -v b="$(r .summary.can.bus_load_budget_percent)" 'BEGIN {exit !(l <= b)}' ||
  problems+=("bus load $(r .summary.can.bus_load_percent) % above the budget")
[[ "$missing" == 0 && "$format_ok" == true ]] || problems+=("the bus log differs from candump's ($missing lines not in candump's log, format ok $format_ok)")
fail_on_problems
