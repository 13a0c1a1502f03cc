#!/usr/bin/env bash
# Installs the Debian packages the project needs, skipping those already present.
# Idempotent. Usage: tools/install-deps.sh [build|all]   (default: build)
set -euo pipefail

build_pkgs=(cmake g++ make pkg-config libeigen3-dev liburdfdom-dev liburdfdom-headers-dev
            libtinyxml2-dev libconsole-bridge-dev nlohmann-json3-dev libcli11-dev libyaml-cpp-dev
            libgtest-dev libbenchmark-dev python3-matplotlib)

want=("${build_pkgs[@]}")

missing=()
for p in "${want[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q >/dev/null
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
