#!/usr/bin/env bash
# Installs the Debian packages the project needs, skipping those already present (idempotent).
# Called by `make test`, `make demo` and `make bench` (`tools/install-deps.sh fuzz` by `make fuzz`); safe to
# run by hand.
set -euo pipefail

packages=(
  cmake g++ make pkg-config                      # toolchain
  clang                                          # the generated dynamics (codegen/README.md: compiler)
  libeigen3-dev                                  # fixed-size linear algebra (hot path)
  liburdfdom-dev liburdfdom-headers-dev libtinyxml2-dev libconsole-bridge-dev   # the generator's URDF input
  libyaml-cpp-dev                                # robot and task configs
  nlohmann-json3-dev libcli11-dev                # reference files / reports, command lines
  libgtest-dev libbenchmark-dev                  # tests, benchmarks
  python3-matplotlib                             # plots (tools/, run with /usr/bin/python3)
  libnanopb-dev nanopb protobuf-compiler python3-protobuf   # FRI messages (nanopb generator runs on /usr/bin/python3)
  zlib1g-dev                                     # CRC-32 of the FRI 2.7 frame (static libz.a)
  libc6-dev                                      # static libc for the fully static iiwa-mpc
  rt-tests stress-ng iproute2                    # cyclictest, load generator, network namespaces (RT/UDP tests)
  qemu-system-x86 busybox-static bash-static can-utils jq kmod xz-utils   # make hil: the VM, its initramfs, CAN
                                                 # tools, step reports, module order (the RT kernel package
                                                 # is downloaded, not installed: tools/hil/fetch-kernel.sh)
  linux-libc-dev                                 # SocketCAN headers (linux/can.h, the drive bus)
  python3-scipy valgrind                         # make wcet: the extreme-value fits, callgrind's instruction counts
)

# `make fuzz` also needs clang's libFuzzer and sanitizer runtimes.
[[ "${1:-}" == fuzz ]] && packages+=(libclang-rt-14-dev)

# Node.js and npm for the independent EDS parser (npm canopen, below): Debian's nodejs and npm, unless a
# node with its npm is already there (NodeSource's nodejs package ships npm and conflicts with Debian's).
command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1 || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# The npm package `canopen` (an independent CANopen implementation: tests/can/eds_check.js reads the
# drive's EDS with it), outside the source tree; IIWA_NPM_PREFIX overrides the place.
npm_deps() {
  local prefix="${IIWA_NPM_PREFIX:-/opt/iiwa-npm}"
  [[ -f "$prefix/node_modules/canopen/package.json" ]] && return 0
  command -v npm >/dev/null 2>&1 || return 0
  echo "install-deps: npm install canopen@6.2.1 into $prefix"
  mkdir -p "$prefix" && npm install --prefix "$prefix" --no-audit --no-fund canopen@6.2.1 >/dev/null 2>&1 ||
    echo "install-deps: npm install canopen failed (the EDS check will report itself skipped)" >&2
}
if [ ${#missing[@]} -eq 0 ]; then
  npm_deps
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo=sudo
log=$(mktemp /tmp/install-deps.XXXXXX.log)
export DEBIAN_FRONTEND=noninteractive
if ! { $sudo apt-get update -q && $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"; } >"$log" 2>&1; then
  echo "install-deps: apt-get failed; its output:" >&2
  tail -n 40 "$log" >&2
  exit 1
fi
rm -f "$log"
npm_deps
