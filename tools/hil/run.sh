#!/usr/bin/env bash
# run.sh (`make hil`): the PREEMPT_RT target in a VM. On the host:
#   1. Debian's linux-image-rt-amd64 kernel and modules out of the .deb into BUILD/hil/kernel
#      (fetch-kernel.sh; an uncompressed vmlinux booted via PVH where it has the entry note);
#   2. what the guest compares against: our MPC tick measured here with the command the guest runs
#      (steps/tcg_slowdown.sh --reference), and (step 3) the binaries' SHA-256;
#   3. the initramfs (mkinitramfs.sh): busybox, bash, the static binaries, the tools with their
#      libraries, the modules, the plan;
#   4. qemu-system-x86_64 (KVM where it boots this kernel, else TCG; HIL_ACCEL) boots it; the guest
#      runs the plan (run-plan.sh) and writes its results into OUT/guest through a 9p share, one
#      folder per step; the serial console goes to OUT/console.log;
#   5. the jitter step's raw histograms are reduced here (compare_cyclictest.sh --reduce-only), and
#      OUT/summary.json = the guest's summary + boot time, accelerator, wall time, host-side checks.
# Exit 0 iff every step passed and the summary has every key; otherwise non-zero with the step and the
# reason, and the last console lines when the guest hung, panicked or stopped early. qemu never
# outlives this script (killed on exit, on its timeout, and by the kernel if this script is killed).
#
# usage: tools/hil/run.sh [--build DIR] [--out DIR] [--timeout S] [--kernel FILE] [--steps a,b]
#                         [--extra-step FILE] [--inject hang|panic|module:NAME] [--smp N] [--mem MIB]
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="$root/build"
out="$root/results/hil"
timeout_s=900
kernel_override=""
steps=""
inject=""
smp=""  # default: 2 with KVM; 1 under TCG (icount, see below)
mem=1024
extra=()
die() { echo "hil: $*" >&2; exit 1; }
while [[ $# -gt 0 ]]; do
  [[ $# -ge 2 || "$1" == -h || "$1" == --help ]] || die "$1 needs a value (see --help)"
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --kernel) kernel_override="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --extra-step) extra+=("$2"); shift 2 ;;
    --inject) inject="$2"; shift 2 ;;
    --smp) smp="$2"; shift 2 ;;
    --mem) mem="$2"; shift 2 ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
[[ "$timeout_s" =~ ^[1-9][0-9]*$ ]] || die "--timeout must be a positive number of seconds"
case "$inject" in ""|hang|panic|module:?*) ;; *) die "--inject must be hang, panic or module:NAME" ;; esac
case "${HIL_ACCEL:-auto}" in auto|kvm|tcg) ;; *) die "HIL_ACCEL must be auto, kvm or tcg (got '$HIL_ACCEL')" ;; esac
t0=$(date +%s.%N)
elapsed() { awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }

for tool in qemu-system-x86_64 jq setpriv; do
  command -v "$tool" >/dev/null || die "$tool not found (tools/install-deps.sh installs qemu-system-x86, jq, util-linux)"
done
bin="$build/bin"
for b in iiwa-mpc iiwa-mpc-bringup iiwa-robot-sim iiwa-drive-sim iiwa-wcet; do [[ -x "$bin/$b" ]] || die "$bin/$b not built (make build)"; done
mkdir -p "$out"
out="$(cd "$out" && pwd)"
rm -rf "$out/guest" "$out/host" "$out/work" "$out/summary.json" "$out/console.log"
mkdir -p "$out/guest" "$out/host" "$out/work"

# ---- 1. the kernel ---------------------------------------------------------------------------------
kernel_env="$("$here/fetch-kernel.sh" "$build/hil/kernel")" || die "cannot obtain Debian's linux-image-rt-amd64 kernel (see above)"
# shellcheck disable=SC1090
source "$kernel_env"
if [[ -n "$kernel_override" ]]; then
  KERNEL_IMAGE="$kernel_override"
  KERNEL_BOOT=given
fi
[[ -s "$KERNEL_IMAGE" ]] || die "kernel image $KERNEL_IMAGE missing or empty"

# ---- 2. what the guest compares against -----------------------------------------------------------
# The steps' settings from this environment (HIL_FRI_SECONDS, HIL_JITTER_SECONDS, HIL_JITTER_STRESS,
# HIL_LOOP_RATE + HIL_LOOP_HORIZON: see tools/hil/steps/*.sh) go to the guest as a file.
env | grep -E '^HIL_(FRI_SECONDS|FRI_PORT|JITTER_SECONDS|JITTER_STRESS|LOOP_RATE|LOOP_HORIZON|VCAN_DEV|CAN_SECONDS|CAN_CONTROLLER|CAN_WATCHDOG|CAN_FEEDBACK_TIMEOUT|CAN_HEARTBEAT_MS|CAN_DEV)=[A-Za-z0-9_.]*$' \
  >"$out/host/settings.env" || true
if [[ -z "$steps" || ",$steps," == *,tcg_slowdown,* ]]; then
  echo "hil: the MPC tick on the host (the reference for the TCG slowdown)" >&2
  "$here/steps/tcg_slowdown.sh" --reference "$out/host/tick.json" "$bin" || die "the host tick measurement failed"
fi

# ---- 3. the initramfs ------------------------------------------------------------------------------
mk=(--kernel-env "$kernel_env" --bin "$bin" --host-ref "$out/host" --out "$out/work/initramfs.cpio")
for e in "${extra[@]}"; do mk+=(--extra-step "$e"); done
[[ "$inject" == module:* ]] && mk+=(--break-module "${inject#module:}")
"$here/mkinitramfs.sh" "${mk[@]}" || die "building the initramfs failed"

# ---- 4. boot ---------------------------------------------------------------------------------------
# The guest keeps the kernel's own clocksource choice (the HPET under TCG: qemu derives it from the
# host's clock). Not tsc=reliable: the kernel would then trust a TSC frequency calibrated at boot under
# emulation, with its clocksource watchdog off, and nothing would check the guest's time.
append="console=ttyS0 quiet panic=-1"
[[ -n "$steps" ]] && append+=" hil.steps=$steps"
[[ "$inject" == hang || "$inject" == panic ]] && append+=" hil.inject=$inject"
if (( ${#extra[@]} )); then
  names=()
  for e in "${extra[@]}"; do names+=("$(basename "$e" .sh)"); done
  append+=" hil.extra=$(IFS=,; echo "${names[*]}")"
fi
# Under TCG the guest runs on instruction-counted virtual time (-icount shift=0: one guest instruction
# = 1 ns; sleep=off: an idle guest's clock jumps to its next timer): what the guest measures and
# meets (periods, deadlines, the robot's reply window) no longer depends on how busy this host is, only
# on the instructions executed, so the plan's verdicts are the same on a loaded CI machine. The price:
# one host thread, and qemu's icount does not bring up a second vCPU (the kernel hangs in SMP boot),
# so the guest has one CPU. With KVM the guest runs in real time on 2 vCPUs.
# KVM only where it runs this kernel: a /dev/kvm that opens and creates VMs can still hang a Linux
# guest before its first console line (seen under nested virtualisation). The probe boots the kernel
# alone (no initramfs) with KVM: usable if it reaches its root-mount panic within HIL_KVM_PROBE_S
# seconds (default 10; about 1 s on a working host). The verdict is kept in BUILD/hil/kvm-probe for this
# boot of the host and this kernel image. HIL_ACCEL=kvm|tcg forces the choice (kvm: refused when the
# probe fails).
kvm_runs_kernel() {
  [[ -r /dev/kvm && -w /dev/kvm ]] || { kvm_why="/dev/kvm is not there or not readable and writable"; return 1; }
  local limit="${HIL_KVM_PROBE_S:-10}" cache="$build/hil/kvm-probe" log="$out/work/kvm-probe.log" key verdict
  [[ "$limit" =~ ^[1-9][0-9]*$ ]] || die "HIL_KVM_PROBE_S must be a positive number of seconds"
  key="$(cat /proc/sys/kernel/random/boot_id 2>/dev/null) $(stat -c '%s %Y' "$KERNEL_IMAGE") $KERNEL_IMAGE"
  if [[ -s "$cache" && "$(head -n 1 "$cache")" == "$key" ]]; then
    verdict="$(sed -n 2p "$cache")"
  else
    : >"$log"
    timeout -s KILL "$limit" setpriv --pdeathsig KILL -- qemu-system-x86_64 -M pc -accel kvm -cpu host -smp 1 -m 256 \
      -nodefaults -no-reboot -display none -serial "file:$log" -kernel "$KERNEL_IMAGE" \
      -append "console=ttyS0 panic=-1" >"$out/work/kvm-probe.out" 2>&1 || true
    if grep -q 'Kernel panic' "$log"; then verdict=ok
    else verdict="a KVM guest of this kernel printed $(wc -c <"$log") bytes and did not reach its root mount within $limit s"; fi
    mkdir -p "$build/hil" && printf '%s\n%s\n' "$key" "$verdict" >"$cache.$$" && mv -f "$cache.$$" "$cache"
  fi
  [[ "$verdict" == ok ]] && return 0
  kvm_why="/dev/kvm is there, but $verdict ($cache)"
  return 1
}
kvm_why=""
case "${HIL_ACCEL:-auto}" in
  auto) if kvm_runs_kernel; then use_kvm=1; else use_kvm=0; echo "hil: not using KVM: $kvm_why; TCG instead" >&2; fi ;;
  kvm) kvm_runs_kernel || die "HIL_ACCEL=kvm, but KVM cannot run the guest: $kvm_why"; use_kvm=1 ;;
  tcg) use_kvm=0 ;;
esac
if (( use_kvm )); then accel=(-accel kvm -cpu host); accel_name=kvm; smp=${smp:-2}
else accel=(-accel tcg,thread=single -cpu max -icount "shift=${HIL_ICOUNT_SHIFT:-0},sleep=off"); accel_name=tcg-icount; smp=${smp:-1}; fi
console="$out/console.log"
: >"$console"
qemu=(qemu-system-x86_64 -name hil -M pc "${accel[@]}" -smp "$smp" -m "$mem" -nodefaults -no-reboot -display none
      -chardev "file,id=con,path=$console" -serial chardev:con
      -kernel "$KERNEL_IMAGE" -initrd "$out/work/initramfs.cpio" -append "$append"
      -fsdev "local,id=hil,path=$out/guest,security_model=none" -device virtio-9p-pci,fsdev=hil,mount_tag=hil
      -pidfile "$out/work/qemu.pid")
printf '%q ' "${qemu[@]}" >"$out/work/qemu.cmd"
qemu_pid=""
stop_qemu() {
  [[ -n "$qemu_pid" ]] || return 0
  if kill -0 "$qemu_pid" 2>/dev/null; then
    kill -TERM "$qemu_pid" 2>/dev/null || true
    for _ in 1 2 3 4 5 6 7 8 9 10; do kill -0 "$qemu_pid" 2>/dev/null || break; sleep 0.2; done
    kill -KILL "$qemu_pid" 2>/dev/null || true
  fi
  wait "$qemu_pid" 2>/dev/null || true
  qemu_pid=""
}
trap stop_qemu EXIT
trap 'stop_qemu; exit 130' INT TERM HUP
last_lines() { echo "--- last console lines ($console) ---" >&2; tail -n "${1:-25}" "$console" >&2; echo "---" >&2; }

echo "hil: booting $KERNEL_PACKAGE ($KERNEL_BOOT: $(basename "$KERNEL_IMAGE")) with qemu ($accel_name, $smp CPUs); timeout ${timeout_s} s" >&2
boot_start=$(date +%s.%N)
# PR_SET_PDEATHSIG: the kernel kills qemu if this script dies, even by SIGKILL.
setpriv --pdeathsig KILL -- "${qemu[@]}" >"$out/work/qemu.out" 2>&1 &
qemu_pid=$!
boot_s="" outcome=""
deadline=$(( SECONDS + timeout_s ))
seen=0
# Polls without forking (the emulator needs this machine's CPUs): mapfile and bash builtins, a
# 0.1 s period until the shell is up (boot time), then 0.5 s.
while :; do
  alive=0
  kill -0 "$qemu_pid" 2>/dev/null && alive=1
  mapfile -t lines <"$console"
  n=$(( ${#lines[@]} - alive ))  # while qemu runs, the last line may still be incomplete
  for ((i = seen; i < n; i++)); do
    case "${lines[i]}" in
      HIL-INIT*)
        boot_s="$(awk -v a="$boot_start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')"
        echo "hil: guest shell up after $boot_s s (${lines[i]#HIL-INIT })" >&2 ;;
      HIL-STEP*) echo "hil: guest: ${lines[i]}" >&2 ;;
      *"Kernel panic - not syncing"*) panic_at=${panic_at:-$SECONDS} ;;
    esac
  done
  (( n > seen )) && seen=$n
  if (( !alive )); then outcome=exited; break; fi
  # panic=-1 reboots (and -no-reboot ends qemu) at once, but a panic that cannot stop the other
  # CPUs may hang: give it 5 s, then stop it.
  if [[ -n "${panic_at:-}" ]] && (( SECONDS - panic_at >= 5 )); then outcome=panic; break; fi
  if (( SECONDS >= deadline )); then outcome=timeout; break; fi
  if [[ -z "$boot_s" ]]; then sleep 0.1; else sleep 0.5; fi
done
qemu_rc=0
[[ "$outcome" == panic ]] && stop_qemu
if [[ "$outcome" == timeout ]]; then
  stop_qemu
  where="$(grep -E '^HIL-(STEP|INIT|MODULES|INJECT)' "$console" | tail -n 1 || true)"
  last_lines 30
  die "the guest did not finish within ${timeout_s} s (killed); last progress: ${where:-none (it never reached /init)}"
fi
if [[ -n "$qemu_pid" ]]; then wait "$qemu_pid" || qemu_rc=$?; fi
qemu_pid=""
guest_s="$(awk -v a="$boot_start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')"
if grep -q '^HIL-FATAL' "$console"; then
  last_lines 20
  die "guest: $(grep -m1 '^HIL-FATAL' "$console" | sed 's/^HIL-FATAL //')"
fi
if grep -q 'Kernel panic' "$console"; then
  last_lines 30
  die "the guest kernel panicked: $(grep -m1 'Kernel panic' "$console" | sed 's/^\[[ 0-9.]*\] //')"
fi
if ! grep -q '^HIL-DONE' "$console"; then
  last_lines 30
  die "qemu exited (code $qemu_rc, $(head -c 300 "$out/work/qemu.out")) before the guest finished the plan"
fi
[[ -s "$out/guest/summary.json" ]] || { last_lines 20; die "the guest finished but wrote no summary.json to the share"; }

# ---- 5. reduce, merge, judge -----------------------------------------------------------------------
summary="$(cat "$out/guest/summary.json")"
problems=()
jdir="$out/guest/steps/jitter"
if [[ -s "$jdir/result.json" ]] && jq -e '.needs_host_reduction == "jitter"' "$jdir/result.json" >/dev/null; then
  if "$root/tools/jitter/compare_cyclictest.sh" --reduce-only --out "$jdir/jitter" --build "$build" >"$jdir/reduce.log" 2>&1; then
    summary="$(jq --slurpfile j <(jq -f "$here/jitter-summary.jq" "$jdir/jitter/summary.json") \
      '. + ($j[0].summary | .jitter = ($summary_jitter + .jitter)) | .jitter += {reduced_on: "host", table: "guest/steps/jitter/jitter/table.md"}' \
      --argjson summary_jitter "$(jq '.jitter // {}' <<<"$summary")" <<<"$summary")"
  else
    problems+=("reducing the guest's jitter files failed: $(tail -n 1 "$jdir/reduce.log")")
  fi
fi
# The guest compared against the checksums we gave it; compare its sums with the files here again.
if [[ -s "$out/guest/steps/binaries/result.json" ]]; then
  mismatch="$(jq -r --rawfile h "$out/host/sha256.txt" '
    ($h | split("\n") | map(select(length > 0) | split("  ") | {key: .[1], value: .[0]}) | from_entries) as $host |
    [.binaries[] | select(.sha256 != $host[.name]) | .name] | join(", ")' "$out/guest/steps/binaries/result.json")"
  [[ -z "$mismatch" ]] || problems+=("binaries differ from the host's build: $mismatch")
fi
required=()
[[ -z "$steps" ]] && required=(kernel preempt_rt binaries_identical rt_setup fri vcan_fd_roundtrip tcg_slowdown cyclictest loop can watchdog_test drive_loss_test can_conformance)
missing="$(jq -r --args '[$ARGS.positional[] as $k | select(has($k) | not) | $k] | join(", ")' "${required[@]}" <<<"$summary" 2>/dev/null || true)"
[[ -z "$missing" ]] || problems+=("summary.json lacks $missing")

wall="$(elapsed)"
problems_json="$(printf '%s\n' "${problems[@]+"${problems[@]}"}" | jq -R -s 'split("\n") | map(select(length > 0))')"
jq --arg boot "$boot_s" --arg guest "$guest_s" --arg wall "$wall" --arg accel "$accel_name" --argjson smp "$smp" \
   --arg pkg "$KERNEL_PACKAGE" --arg debv "$KERNEL_DEB_VERSION" --arg kboot "$KERNEL_BOOT" \
   --arg uptime "$(sed -n 's/^HIL-INIT shell up at uptime \([0-9.]*\) s.*/\1/p' "$console" | head -n 1)" \
   --argjson host_problems "$problems_json" --arg host "$(uname -srm)" '
  . + {boot: {to_shell_s: ($boot | tonumber? // null), guest_uptime_at_shell_s: ($uptime | tonumber? // null),
              guest_run_s: ($guest | tonumber), kernel_image: $kboot},
       vm: {accelerator: $accel, cpus: $smp, machine: "pc", host: $host},
       kernel: ((.kernel // {}) + {package: $pkg, deb_version: $debv}),
       host_problems: $host_problems, make_hil_wall_s: ($wall | tonumber),
       timing_note: ("Guest timings (" + $accel + ") are functional evidence only: emulation slows compute and adds latency; they say nothing about RT performance on hardware.")}
  | .status = (if .status == "ok" and ($host_problems | length) == 0 then "ok" else "failed" end)' \
  <<<"$summary" >"$out/summary.json"

status="$(jq -r .status "$out/summary.json")"
jq -r '"hil: kernel \(.kernel.release) \(.kernel.version) preempt_rt=\(.preempt_rt)",
  "hil: boot to shell \(.boot.to_shell_s) s, guest run \(.boot.guest_run_s) s, make hil \(.make_hil_wall_s) s (\(.vm.accelerator))",
  "hil: binaries_identical=\(.binaries_identical) vcan_fd_roundtrip=\(.vcan_fd_roundtrip) tcg_slowdown=\(.tcg_slowdown)",
  "hil: rt_setup \(.rt_setup.steps // {} | tostring)",
  "hil: fri \(.fri.rate_hz // "-") Hz N=\(.fri.horizon // "-"): messages \(.fri.messages // {} | tostring) COMMANDING_ACTIVE=\(.fri.reached_commanding_active // false) max ee error \(.fri.max_judged_ee_error_mm // "-") mm",
  "hil: cyclictest \(.cyclictest // {} | tostring), loop \(.loop // {} | tostring) (us)"' "$out/summary.json" >&2 || true
if [[ "$status" != ok ]]; then
  jq -r '(.steps // {} | to_entries[] | select(.value.ok | not) | "hil: step \(.key) FAILED: \(.value.reason)"), (.host_problems[] | "hil: \(.)")' \
    "$out/summary.json" >&2
  last_lines 25
  die "FAILED (results in $out)"
fi
echo "hil: ok ($out/summary.json)" >&2
