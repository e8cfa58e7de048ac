#!/usr/bin/env bash
# Installs the Debian 12 packages the build, tests and demo need; does nothing when
# they are all present. Sourced by demo.sh and test.sh.
set -euo pipefail

FORMATION_PACKAGES=(
  cmake ninja-build g++ pkg-config
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib binutils-arm-none-eabi
  cpputest libeigen3-dev libtomlplusplus-dev libcli11-dev
  python3 python3-can python3-canmatrix python3-matplotlib python3-numpy python3-distributed
  user-mode-linux kmod iproute2 can-utils
  qemu-system-arm
  clang libclang-rt-14-dev clang-tidy
)

formation_install_deps() {
  local missing=()
  for p in "${FORMATION_PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if ((${#missing[@]} == 0)); then
    return 0
  fi
  echo "formation: installing Debian packages: ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# Debian's python3-can/-canmatrix/-matplotlib live in the system interpreter; a pyenv
# or venv python3 earlier on PATH would not see them.
FORMATION_PYTHON=/usr/bin/python3
export FORMATION_PYTHON
