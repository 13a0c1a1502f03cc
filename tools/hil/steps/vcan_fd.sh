#!/usr/bin/env bash
# Step vcan_fd: `ip link add dev vcan0 type vcan`; at the classical MTU (16, set explicitly: a new vcan
# is FD-capable) a CAN FD frame is refused; at MTU 72 (CANFD_MTU) CAN FD frames round-trip: can-utils'
# candump on vcan0 receives exactly the frames cansend sent (64, 12 and 48 data bytes; BRS and ESI
# flags; 11- and 29-bit ids), compared in candump's log format (-L: "(time) vcan0 ID##FLAGSDATA").
source "$HIL_TOOLS/steps/lib.sh"

dev="${HIL_VCAN_DEV:-vcan0}"
frames=(
  "123##1$(printf '%02X' $(seq 0 63) | tr -d ' \n')"
  "1ABCDEF0##0$(printf '%02X' $(seq 100 111) | tr -d ' \n')"
  "7FF##3$(printf '%02X' $(seq 200 247) | tr -d ' \n')"
)
cleanup() { ip link del dev "$dev" 2>/dev/null || true; }
trap cleanup EXIT

result() {  # result ROUNDTRIP MTU REFUSED_AT_16 [FDF_FLAG_SET]
  write_result --argjson ok "$1" --arg mtu "$2" --argjson refused "$3" --arg dev "$dev" --argjson n "${#frames[@]}" \
    --argjson fdf "${4:-null}" '{summary: {vcan_fd_roundtrip: $ok, vcan: {device: $dev, mtu: ($mtu | tonumber? // null),
      fd_frames: $n, fd_refused_at_mtu_16: $refused, rx_flags_fdf: $fdf}}}'
}
result false "" false

ip link del dev "$dev" 2>/dev/null || true
ip link add dev "$dev" type vcan 2>"$HIL_OUT/ip.err" || fail "ip link add dev $dev type vcan: $(cat "$HIL_OUT/ip.err")"
echo "new $dev: MTU $(cat "/sys/class/net/$dev/mtu")"
ip link set "$dev" mtu 16 || fail "ip link set $dev mtu 16 (CAN_MTU) failed"
ip link set "$dev" up || fail "ip link set $dev up failed"
mtu="$(cat "/sys/class/net/$dev/mtu")"
[[ "$mtu" == 16 ]] || fail "$dev MTU is $mtu after setting 16 (CAN_MTU)"
refused=false
if cansend "$dev" "${frames[0]}" >"$HIL_OUT/cansend16.log" 2>&1; then
  fail "cansend of a CAN FD frame succeeded on MTU 16 (expected: not CAN FD capable)"
fi
refused=true
echo "MTU 16: CAN FD frame refused ($(tr '\n' ' ' <"$HIL_OUT/cansend16.log"))"

ip link set "$dev" down
ip link set "$dev" mtu 72 || fail "ip link set $dev mtu 72 failed"
ip link set "$dev" up
mtu="$(cat "/sys/class/net/$dev/mtu")"
[[ "$mtu" == 72 ]] || fail "$dev MTU is $mtu after setting 72"
result false "$mtu" "$refused"

candump -L -n "${#frames[@]}" -T 10000 "$dev" >"$HIL_OUT/candump.log" 2>"$HIL_OUT/candump.err" &
dump=$!
sleep 0.5  # candump binds its socket
for f in "${frames[@]}"; do
  cansend "$dev" "$f" 2>>"$HIL_OUT/cansend.err" || { kill "$dump" 2>/dev/null; fail "cansend $dev $f: $(cat "$HIL_OUT/cansend.err")"; }
  echo "sent     $f"
done
wait "$dump" || true
printf '%s\n' "${frames[@]}" >"$HIL_OUT/sent.txt"
awk '{print $3}' "$HIL_OUT/candump.log" >"$HIL_OUT/received.txt"
sed 's/^/received /' "$HIL_OUT/received.txt"
# Linux >= 6.0 marks every CAN FD frame it delivers with CANFD_FDF (0x04, include/uapi/linux/can.h), so
# candump's flags nibble reads BRS|ESI|FDF; older kernels leave it clear. Expected: the sent frame with
# its flags, FDF set or not, the same on every frame.
expect_fdf() {
  local id rest
  while IFS= read -r line; do
    id="${line%%##*}" rest="${line#*##}"
    printf '%s##%X%s\n' "$id" $(( 0x${rest:0:1} | 4 )) "${rest:1}"
  done
}
fdf=false
if cmp -s "$HIL_OUT/sent.txt" "$HIL_OUT/received.txt"; then
  :
elif expect_fdf <"$HIL_OUT/sent.txt" | cmp -s - "$HIL_OUT/received.txt"; then
  fdf=true
else
  fail "received frames differ from the sent ones (sent.txt vs received.txt; candump: $(head -c 300 "$HIL_OUT/candump.err"))"
fi
awk '{print $2}' "$HIL_OUT/candump.log" | grep -qvx "$dev" && fail "candump saw frames on another interface"
result true "$mtu" "$refused" "$fdf"
echo "CAN FD round trip over $dev (MTU $mtu): ${#frames[@]} frames identical (CANFD_FDF set on receive: $fdf)"
