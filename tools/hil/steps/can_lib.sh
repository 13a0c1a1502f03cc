# Helpers of the drive-bus steps (can.sh, watchdog_test.sh, drive_loss_test.sh), sourced after lib.sh:
# a fresh CAN FD vcan, candump on it for the whole step, iiwa-drive-sim and iiwa-mpc --transport can as
# two processes (both --rt enforce, on different CPUs where there are two), at the rate and horizon the
# tcg_slowdown step chose for the MPC (HIL_RATE, HIL_HORIZON). As the fri step, the controller's run is
# judged without its deadline misses (--max-deadline-miss-ratio 1: guest timing is functional evidence;
# the misses are reported). When tcg_slowdown found no rate (the emulator is too
# slow for the MPC at any rate), the bus is tested at 100 Hz with the TSID controller, whose tick fits
# there: the bus, the drives and their faults do not depend on the controller (the MPC over the bus is
# tested in-process on the host, tests/can). HIL_CAN_CONTROLLER overrides (cl | ol | tsid).
#   HIL_CAN_ROBOT, HIL_CAN_TASK: both programs run that robot (--robot) on that task file of robot/tasks
#   ($HIL_TASKS; the bus has one drive per joint); unset: the iiwa 14 on the built-in task.
#   HIL_CAN_DEV (vcan0), HIL_CAN_WATCHDOG (the drives' watchdog, periods), HIL_CAN_FEEDBACK_TIMEOUT (SYNCs
#   without a drive's feedback before the master declares it lost), HIL_CAN_HEARTBEAT_MS (the producer
#   time; default 8 periods, at least 20 ms).
# The watchdog and the feedback timeout are the product's defaults (3 periods, 2 SYNCs): the guest runs
# on instruction-counted virtual time (run.sh), so the host's load does not stall it. (On real time
# under TCG a loaded host stalled the guest by 30-100 ms, which a 3-period watchdog rightly takes for a
# dead controller.)
can_dev="${HIL_CAN_DEV:-vcan0}"
if [[ -n "${HIL_RATE:-}" && -n "${HIL_HORIZON:-}" ]]; then
  rate="$HIL_RATE" horizon="$HIL_HORIZON" controller="${HIL_CAN_CONTROLLER:-cl}" chosen_by=tcg_slowdown
else
  rate=100 horizon="" controller="${HIL_CAN_CONTROLLER:-tsid}" chosen_by="fallback: tcg_slowdown chose no MPC rate"
fi
echo "drive bus at $rate Hz, controller $controller (${chosen_by})"
period_ms=$(awk -v r="$rate" 'BEGIN {printf "%.6g", 1000 / r}')
watchdog="${HIL_CAN_WATCHDOG:-3}"
feedback_timeout="${HIL_CAN_FEEDBACK_TIMEOUT:-2}"
heartbeat_ms="${HIL_CAN_HEARTBEAT_MS:-$(awk -v p="$period_ms" 'BEGIN {h = 8 * p; print (h < 20 ? 20 : int(h + 0.5))}')}"
robot_args=()
if [[ -n "${HIL_CAN_ROBOT:-}" ]]; then
  robot_args=(--robot "$HIL_CAN_ROBOT" --config "$HIL_TASKS/${HIL_CAN_TASK:?HIL_CAN_TASK names the task file of HIL_CAN_ROBOT}")
  [[ -s "${robot_args[3]}" ]] || fail "the task file ${robot_args[3]} is missing (mkinitramfs.sh copies robot/tasks)"
fi
mpc_cpu="$(last_cpu)"
sim_cpu=0
(( mpc_cpu > 0 )) || sim_cpu=-1
can_pids=()

can_cleanup() {
  for p in "${can_pids[@]}"; do kill "$p" 2>/dev/null || true; done
  ip link del dev "$can_dev" 2>/dev/null || true
}
trap can_cleanup EXIT

# A new CAN FD capable vcan (MTU 72).
can_setup() {
  ip link del dev "$can_dev" 2>/dev/null || true
  ip link add dev "$can_dev" type vcan 2>"$HIL_OUT/ip.err" || fail "ip link add dev $can_dev type vcan: $(cat "$HIL_OUT/ip.err")"
  ip link set "$can_dev" mtu 72 || fail "ip link set $can_dev mtu 72 failed"
  ip link set "$can_dev" up || fail "ip link set $can_dev up failed"
  [[ -x "$HIL_BIN/iiwa-drive-sim" ]] || fail "$HIL_BIN/iiwa-drive-sim missing (add it to STATIC_BINARIES in mkinitramfs.sh)"
}

# candump -L of the whole bus into $HIL_OUT/candump.log (background), with a 4 MiB socket receive
# buffer: the master's start-up (identity, PDO layout and parameters of seven drives by SDO with
# read-back) is a burst of about 1200 frames that candump, emulated, would otherwise lose in part.
can_dump_start() {
  candump -L -r 4194304 "$can_dev" >"$HIL_OUT/candump.log" 2>"$HIL_OUT/candump.err" &
  can_pids+=($!)
  dump_pid=$!
  sleep 0.3
}
can_dump_stop() { kill "$dump_pid" 2>/dev/null || true; wait "$dump_pid" 2>/dev/null || true; }

# can_drive_sim SECONDS [--fault ...]: the robot's drives (background; pid in $sim_pid).
can_drive_sim() {
  local seconds="$1"
  shift
  "$HIL_BIN/iiwa-drive-sim" "${robot_args[@]}" --can-if "$can_dev" --rate "$rate" --duration "$seconds" --plant "${HIL_PLANT:-ideal}" \
    --rt enforce --priority 80 \
    --cpu "$sim_cpu" --report "$HIL_OUT/drives.json" "$@" >"$HIL_OUT/drives.log" 2>&1 &
  sim_pid=$!
  can_pids+=("$sim_pid")
  sleep 0.3
  kill -0 "$sim_pid" 2>/dev/null || fail "iiwa-drive-sim did not start: $(tail -n 3 "$HIL_OUT/drives.log")"
}

# can_mpc SECONDS: the controller as bus master (background; pid in $mpc_pid).
can_mpc() {
  local seconds="$1"
  local h=()
  [[ -n "$horizon" ]] && h=(--horizon "$horizon")
  "$HIL_BIN/iiwa-mpc" "${robot_args[@]}" --transport can --can-if "$can_dev" --controller "$controller" --rate "$rate" "${h[@]}" "${mpc_args[@]}" \
    --duration "$seconds" --rt enforce \
    --priority 80 --cpu "$mpc_cpu" --connect-timeout 30 --warmup-cycles "$rate" --max-deadline-miss-ratio 1 \
    --can-watchdog-cycles "$watchdog" \
    --can-feedback-timeout "$feedback_timeout" --can-heartbeat-ms "$heartbeat_ms" --can-rx-window 0.9 \
    --report "$HIL_OUT/mpc.json" --log "$HIL_OUT/mpc.csv" --can-log "$HIL_OUT/bus.log" >"$HIL_OUT/mpc.log" 2>&1 &
  mpc_pid=$!
  can_pids+=("$mpc_pid")
}

# Waits until the controller's loop commands (command frames with enable operation, 0x000F for node 1,
# on the bus) for at least N frames, or fails after SECONDS.
can_wait_commanding() {  # can_wait_commanding N SECONDS
  local n="$1" t="$2" i
  for ((i = 0; i < t * 10; i++)); do
    (( $(grep -c " 200##.\{9\}0F00" "$HIL_OUT/candump.log" 2>/dev/null || true) >= n )) && return 0
    kill -0 "$mpc_pid" 2>/dev/null || fail "iiwa-mpc ended before commanding: $(tail -n 3 "$HIL_OUT/mpc.log")"
    sleep 0.1
  done
  fail "no $n enabled command frames on $can_dev within $t s: $(tail -n 3 "$HIL_OUT/mpc.log")"
}

# can_finish LINGER_S: waits for the controller (exit code in $mrc), lets the drives run LINGER_S more,
# stops them (exit code in $src) and candump, and prints both programs' logs.
can_finish() {
  mrc=0
  wait "$mpc_pid" || mrc=$?
  sleep "$1"
  kill -TERM "$sim_pid" 2>/dev/null || true
  src=0
  wait "$sim_pid" || src=$?
  can_dump_stop
  sed 's/^/mpc:    /' "$HIL_OUT/mpc.log"
  sed 's/^/drives: /' "$HIL_OUT/drives.log"
}

# Timestamps (s) of the candump lines whose frame matches the extended regex.
can_times() { awk -v re="$1" '$3 ~ re {gsub(/[()]/, "", $1); print $1}' "$HIL_OUT/candump.log"; }
