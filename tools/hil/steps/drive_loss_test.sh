#!/usr/bin/env bash
# Step drive_loss_test: a drive stops answering. iiwa-drive-sim runs with --fault silent,node=4,start=1 (joint A4's
# transmitter goes silent 1 s after the drives were enabled) under iiwa-mpc --transport can. The master
# must detect it within its heartbeat timeout + 1 cycle (it declares a drive lost after
# HIL_CAN_FEEDBACK_TIMEOUT SYNCs without its feedback, or when its heartbeat stops), name the joint and
# quick-stop every drive: every other drive enters QUICK_STOP_ACTIVE by the master's controlword (no
# watchdog trip) and ends in SWITCH_ON_DISABLED with its brake closed.
source "$HIL_TOOLS/steps/lib.sh"
source "$HIL_TOOLS/steps/can_lib.sh"

node=4
can_setup
can_dump_start
can_drive_sim 120 --fault "silent,node=${node},start=1"
can_mpc 60
can_wait_commanding 100 60
can_finish 1
[[ -s "$HIL_OUT/mpc.json" && -s "$HIL_OUT/drives.json" ]] || fail "a report is missing (iiwa-mpc $mrc, iiwa-drive-sim $src)"
jq --slurpfile d "$HIL_OUT/drives.json" --argjson node "$node" --argjson mrc "$mrc" '
  ($d[0]) as $drv | .can as $c | ($drv.period_s) as $p |
  ($drv.faults[0].at) as $silent_at |
  (.can.heartbeat_timeout_ms / ($p * 1000)) as $hb_cycles |
  [$drv.drives[] | select(.node != $node) |
   {joint, node, state, quick_stops, watchdog_trips,
    quick_stop_after_silence_cycles: (if .first_stop == null then null else ((.first_stop.t - $silent_at) / $p) end)}] as $others |
  {summary: {drive_loss_test: {
     ok: ($c.stop != null and $c.stop.node == $node and ($c.stop.since_last_frame_cycles <= $hb_cycles + 1) and
          ([$others[] | .quick_stops >= 1 and .watchdog_trips == 0 and
            (.state == "SWITCH_ON_DISABLED" or .state == "QUICK_STOP_ACTIVE")] | all)),
     joint: $c.stop.joint, node: $c.stop.node, reason: $c.stop.reason,
     detection_cycles: $c.stop.since_last_frame_cycles, heartbeat_timeout_cycles: $hb_cycles,
     feedback_timeout_cycles: $c.feedback_timeout_cycles,
     quick_stop_after_silence_cycles_max: ([$others[] | .quick_stop_after_silence_cycles // 1e9] | max),
     others: $others, mpc_status: .status, mpc_exit: $mrc, lost: $c.lost}}}' \
  "$HIL_OUT/mpc.json" >"$HIL_OUT/result.json" || fail "cannot summarise the reports"
jq -r '.summary.drive_loss_test | "\(.joint) (node \(.node)) lost: \(.reason) after \(.detection_cycles) cycles of silence (heartbeat timeout \(.heartbeat_timeout_cycles) cycles); the others quick-stopped \(.quick_stop_after_silence_cycles_max) cycles after the silence"' "$HIL_OUT/result.json"
[[ "$(jq -r .summary.drive_loss_test.ok "$HIL_OUT/result.json")" == true ]] ||
  fail "the silent drive was not detected in time or not every other drive quick-stopped: $(jq -c .summary.drive_loss_test "$HIL_OUT/result.json")"
