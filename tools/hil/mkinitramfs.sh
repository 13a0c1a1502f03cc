#!/usr/bin/env bash
# mkinitramfs.sh: the HIL VM's initramfs (an uncompressed newc cpio; qemu -initrd):
#   /init                         tools/hil/init (busybox sh)
#   /bin                          busybox (busybox-static; /init links its applets), bash (bash-static)
#   /usr/bin, /lib*, ...          jq, cyclictest, cansend, candump, each with exactly the libraries ldd names
#   /hil/bin                      the static binaries (STATIC_BINARIES), unmodified; their SHA-256 in
#                                 HOST_REF/sha256.txt and /hil/host/sha256.txt
#   /hil/tools/hil, /hil/tools/jitter   the plan (run-plan.sh, steps/) and compare_cyclictest.sh
#   /hil/tools/wcet               tools/wcet/run.sh (the wcet step)
#   /hil/robot/tasks              robot/tasks/*.yaml (the task files of the steps that run another robot)
#   /hil/host                     what the host measured for the guest (sha256.txt, tick.json)
#   /lib/modules/<release>/...    the modules the plan needs, from the same kernel package, with
#                                 /etc/hil/modules: their load order (modprobe --show-depends)
#   /hil/extra/NAME.sh            --extra-step files (steps added for one run; run-plan.sh --extra-step)
# usage: mkinitramfs.sh --kernel-env FILE --bin DIR --host-ref DIR --out FILE [--extra-step FILE]...
#                       [--break-module NAME]
#   --break-module NAME  fault injection for the tests: NAME.ko is truncated, so the guest's insmod fails.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
tools="$(cd "$here/.." && pwd)"
die() { echo "mkinitramfs: $*" >&2; exit 1; }
kernel_env="" bin="" host_ref="" out="" break_module=""
extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --kernel-env) kernel_env="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    --host-ref) host_ref="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --break-module) break_module="$2"; shift 2 ;;
    --extra-step) extra+=("$2"); shift 2 ;;
    *) die "unknown option '$1'" ;;
  esac
done
[[ -s "$kernel_env" && -d "$bin" && -d "$host_ref" && -n "$out" ]] ||
  die "usage: $0 --kernel-env FILE --bin DIR --host-ref DIR --out FILE [--break-module NAME]"
# shellcheck disable=SC1090
source "$kernel_env"

# Our static binaries, copied unmodified (their SHA-256 go to HOST_REF/sha256.txt for the binaries step).
STATIC_BINARIES=(iiwa-mpc iiwa-mpc-bringup iiwa-robot-sim iiwa-drive-sim iiwa-wcet)
# The modules the plan needs: the 9p share over virtio-pci (results), the CAN stack and vcan.
MODULES=(virtio_pci 9pnet_virtio 9p can can-raw can-dev vcan)
# Dynamically linked tools the plan runs (copied with their libraries).
TOOLS=(jq cyclictest cansend candump)

busybox=/bin/busybox
bash_static=/bin/bash-static
[[ -x "$bash_static" ]] || die "$bash_static missing (apt-get install bash-static)"
"$busybox" --list >/dev/null 2>&1 || die "$busybox missing (apt-get install busybox-static)"
[[ "$(readelf -l "$busybox")" != *"program interpreter"* ]] || die "$busybox is not the static busybox (apt-get install busybox-static)"
for b in "${STATIC_BINARIES[@]}"; do [[ -x "$bin/$b" ]] || die "$bin/$b not built (make build)"; done

root="$(mktemp -d "${TMPDIR:-/tmp}/hil-initramfs.XXXXXX")"
trap 'rm -rf "$root"' EXIT
mkdir -p "$root"/{bin,sbin,usr/bin,usr/sbin,etc/hil,dev,proc,sys,tmp,run,results,hil/bin,hil/host,hil/tools/hil,hil/tools/jitter,hil/tools/wcet}

cp "$busybox" "$root/bin/busybox"
ln -s busybox "$root/bin/sh"  # the other applets' links: /init runs busybox --install -s at boot
cp "$bash_static" "$root/bin/bash"

copy_with_libs() {  # the tool and every path ldd names for it, at the same paths
  local tool="$1" path lib
  path="$(command -v "$tool")" || die "$tool not found (tools/install-deps.sh installs it)"
  mkdir -p "$root$(dirname "$path")"
  cp -L "$path" "$root$path"
  for lib in $(ldd "$path" | awk '$2 == "=>" && $3 ~ /^\// {print $3} $1 ~ /^\// {print $1}'); do
    mkdir -p "$root$(dirname "$lib")"
    cp -L "$lib" "$root$lib"
  done
}
for t in "${TOOLS[@]}"; do copy_with_libs "$t"; done

(cd "$bin" && sha256sum "${STATIC_BINARIES[@]}") >"$host_ref/sha256.txt"
for b in "${STATIC_BINARIES[@]}"; do cp "$bin/$b" "$root/hil/bin/"; done
cp -r "$here/run-plan.sh" "$here/steps" "$here/jitter-summary.jq" "$root/hil/tools/hil/"
cp "$tools/jitter/compare_cyclictest.sh" "$root/hil/tools/jitter/"
cp "$tools/wcet/run.sh" "$root/hil/tools/wcet/"
mkdir -p "$root/hil/robot" && cp -r "$tools/../robot/tasks" "$root/hil/robot/"
cp -r "$host_ref/." "$root/hil/host/"
cp "$here/init" "$root/init"
for e in "${extra[@]}"; do
  [[ -f "$e" ]] || die "--extra-step $e: no such file"
  mkdir -p "$root/hil/extra"
  cp "$e" "$root/hil/extra/"
done
chmod 0755 "$root/init" "$root/hil/tools/hil/run-plan.sh" "$root/hil/tools/hil/steps/"*.sh

# Modules in load order, each once.
: >"$root/etc/hil/modules"
for m in "${MODULES[@]}"; do
  deps="$(modprobe -d "$MODULES_ROOT" -S "$KERNEL_RELEASE" --show-depends "$m" 2>&1)" ||
    die "module $m not in $KERNEL_PACKAGE: $deps"
  while read -r kind path _; do
    [[ "$kind" == insmod ]] || continue
    rel="${path#"$MODULES_ROOT"}"
    grep -qFx "$rel" "$root/etc/hil/modules" && continue
    mkdir -p "$root$(dirname "$rel")"
    cp "$path" "$root$rel"
    echo "$rel" >>"$root/etc/hil/modules"
  done <<<"$deps"
done
if [[ -n "$break_module" ]]; then
  victim="$(grep -E "/${break_module}\.ko(\.[a-z]+)?$" "$root/etc/hil/modules" | head -n 1)" ||
    die "--break-module $break_module: not among the modules"
  head -c 4096 "$MODULES_ROOT$victim" >"$root$victim"
  echo "mkinitramfs: $victim truncated to 4096 bytes (--break-module)" >&2
fi
echo "$KERNEL_RELEASE" >"$root/etc/hil/kernel-release"
mknod -m 600 "$root/dev/console" c 5 1 2>/dev/null || true  # the kernel's built-in initramfs has one too

mkdir -p "$(dirname "$out")"
(cd "$root" && find . | LC_ALL=C sort | "$busybox" cpio -o -H newc -R 0:0 >"$out.tmp" 2>/dev/null) || die "cpio failed"
mv "$out.tmp" "$out"
echo "mkinitramfs: $out ($(( $(wc -c <"$out") / 1024 )) KiB, $(wc -l <"$root/etc/hil/modules") modules)" >&2
