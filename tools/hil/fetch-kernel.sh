#!/usr/bin/env bash
# fetch-kernel.sh DIR: Debian's PREEMPT_RT kernel for the HIL VM, taken out of its package into DIR
# (the build folder), never installed on this host:
#   1. resolve the metapackage linux-image-rt-amd64 to the kernel package it depends on
#      (linux-image-6.1.0-NN-rt-amd64);
#   2. `apt-get download` that .deb and `dpkg-deb -x` it into DIR/<package>/root;
#   3. decompress the bzImage's payload (boot protocol header: setup_sects at 0x1f1, payload_offset
#      at 0x248, payload_length at 0x24c) into an uncompressed ELF vmlinux; if it carries the PVH entry
#      note (XEN_ELFNOTE_PHYS32_ENTRY, type 18) qemu's -kernel boots it directly, else the bzImage is used;
#   4. `depmod -b` on the extracted tree, so `modprobe -d ... --show-depends` gives module load orders.
# Prints the resulting kernel.env (KERNEL_PACKAGE, KERNEL_RELEASE, KERNEL_IMAGE, KERNEL_BOOT=pvh|bzimage,
# MODULES_ROOT, KERNEL_CONFIG) path on stdout. Idempotent: a complete DIR/<package> is reused.
# Exit 0 ok, 1 the package cannot be obtained or is not what we expect (the reason on stderr).
set -euo pipefail

die() { echo "fetch-kernel: $*" >&2; exit 1; }
[[ $# -eq 1 ]] || die "usage: $0 DIR"
dir="$1"
meta=linux-image-rt-amd64
mkdir -p "$dir"
dir="$(cd "$dir" && pwd)"

for tool in apt-cache apt-get dpkg-deb dd od xz readelf depmod modprobe; do
  command -v "$tool" >/dev/null || die "$tool not found (tools/install-deps.sh installs kmod, xz-utils, binutils)"
done

resolve() { apt-cache depends "$meta" 2>/dev/null | awk '/^ *Depends: linux-image-[0-9]/ && !n++ {print $2}'; }
pkg="$(resolve || true)"
if [[ -z "$pkg" ]]; then
  echo "fetch-kernel: $meta unknown to apt-cache; running apt-get update" >&2
  sudo=""; [[ "$(id -u)" == 0 ]] || sudo=sudo
  $sudo apt-get update -q >"$dir/apt-update.log" 2>&1 || { tail -n 20 "$dir/apt-update.log" >&2; die "apt-get update failed"; }
  pkg="$(resolve || true)"
fi
[[ -n "$pkg" ]] || die "cannot resolve $meta to a kernel package (is Debian's main archive in the apt sources?)"

kdir="$dir/$pkg"
env_file="$kdir/kernel.env"
if [[ -s "$env_file" ]]; then
  # shellcheck disable=SC1090
  source "$env_file"
  if [[ -s "$KERNEL_IMAGE" && -d "$MODULES_ROOT/lib/modules/$KERNEL_RELEASE" ]]; then
    echo "$env_file"
    exit 0
  fi
fi

rm -rf "$kdir"
mkdir -p "$kdir/deb"
echo "fetch-kernel: apt-get download $pkg" >&2
# apt's download sandbox user must be able to write the folder.
chmod 0777 "$kdir/deb"
if ! (cd "$kdir/deb" && apt-get download -q "$pkg") >"$kdir/download.log" 2>&1; then
  tail -n 20 "$kdir/download.log" >&2
  die "apt-get download $pkg failed"
fi
deb="$(ls "$kdir"/deb/"${pkg}"_*.deb 2>/dev/null | head -n 1)"
[[ -n "$deb" ]] || die "apt-get download left no ${pkg}_*.deb in $kdir/deb"
dpkg-deb -x "$deb" "$kdir/root" || die "dpkg-deb -x $deb failed"

release="${pkg#linux-image-}"
bz="$kdir/root/boot/vmlinuz-$release"
config="$kdir/root/boot/config-$release"
[[ -s "$bz" ]] || die "$deb has no boot/vmlinuz-$release"
[[ -s "$config" ]] || die "$deb has no boot/config-$release"
[[ -d "$kdir/root/lib/modules/$release" ]] || die "$deb has no lib/modules/$release"
grep -qx 'CONFIG_PREEMPT_RT=y' "$config" || die "$pkg is not a PREEMPT_RT kernel (CONFIG_PREEMPT_RT not set in its config)"

# --- the uncompressed vmlinux inside the bzImage -------------------------------------------------
u8() { od -A n -t u1 -j "$2" -N 1 "$1" | tr -d ' '; }
u32() { od -A n -t u4 -j "$2" -N 4 "$1" | tr -d ' '; }
image="$bz"
boot=bzimage
setup_sects=$(u8 "$bz" $((0x1f1)))
payload_offset=$(u32 "$bz" $((0x248)))
payload_length=$(u32 "$bz" $((0x24c)))
start=$(( (setup_sects + 1) * 512 + payload_offset ))
magic=$(od -A n -t x1 -j "$start" -N 6 "$bz" | tr -d ' ')
case "$magic" in
  fd377a585a00*) decompress=(xz -dc --single-stream) ;;
  1f8b*) decompress=(gzip -dc) ;;
  28b52ffd*) decompress=(zstd -dc) ;;
  *) decompress=() ; echo "fetch-kernel: unknown payload compression (magic $magic): booting the bzImage" >&2 ;;
esac
if [[ ${#decompress[@]} -gt 0 ]] && command -v "${decompress[0]}" >/dev/null; then
  # The payload ends with the 4-byte uncompressed size: single-stream decoders stop before it.
  if dd if="$bz" iflag=skip_bytes,count_bytes skip="$start" count="$payload_length" bs=1M status=none |
       "${decompress[@]}" >"$kdir/vmlinux" 2>"$kdir/decompress.log"; then
    notes="$(readelf -n "$kdir/vmlinux" 2>/dev/null || true)"
    if [[ "$notes" == *"Unknown note type: (0x00000012)"* ]]; then
      image="$kdir/vmlinux"
      boot=pvh
    else
      echo "fetch-kernel: the vmlinux has no PVH entry note: booting the bzImage" >&2
    fi
  else
    echo "fetch-kernel: decompressing the payload failed ($(head -c 200 "$kdir/decompress.log")): booting the bzImage" >&2
  fi
fi
[[ "$boot" == pvh ]] || rm -f "$kdir/vmlinux"

depmod -b "$kdir/root" "$release" || die "depmod -b $kdir/root $release failed"
deb_version="$(dpkg-deb -f "$deb" Version 2>/dev/null || echo unknown)"
rm -rf "$kdir/deb"

cat >"$env_file" <<ENV
KERNEL_PACKAGE=$pkg
KERNEL_DEB_VERSION=$deb_version
KERNEL_RELEASE=$release
KERNEL_IMAGE=$image
KERNEL_BOOT=$boot
KERNEL_CONFIG=$config
MODULES_ROOT=$kdir/root
ENV
echo "fetch-kernel: $pkg ready ($boot: $image)" >&2
echo "$env_file"
