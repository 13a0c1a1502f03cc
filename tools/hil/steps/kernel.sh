#!/usr/bin/env bash
# Step kernel: the running kernel is PREEMPT_RT (uname -v says so and /sys/kernel/realtime is 1).
source "$HIL_TOOLS/steps/lib.sh"

release="$(uname -r)"
version="$(uname -v)"
realtime="$(cat /sys/kernel/realtime 2>/dev/null || echo absent)"
clocksource="$(cat /sys/devices/system/clocksource/clocksource0/current_clocksource 2>/dev/null || echo unknown)"
preempt_rt=false
[[ "$version" == *PREEMPT_RT* ]] && preempt_rt=true
write_result --arg r "$release" --arg v "$version" --arg m "$(uname -m)" --arg rt "$realtime" \
  --argjson p "$preempt_rt" --arg cpus "$(nproc --all)" --arg cs "$clocksource" \
  '{summary: {kernel: {release: $r, version: $v, machine: $m, cpus: ($cpus | tonumber)}, preempt_rt: $p},
    sys_kernel_realtime: $rt, clocksource: $cs}'
echo "kernel $release: $version (/sys/kernel/realtime: $realtime, clocksource $clocksource)"
[[ "$preempt_rt" == true ]] || fail "uname -v does not say PREEMPT_RT: $version"
[[ "$realtime" == 1 ]] || fail "/sys/kernel/realtime is '$realtime', not 1"
