#!/usr/bin/env bash
# Installs every Debian 12 package ballplate needs to build, run and test.
# Idempotent; run as root. Both README commands call it first.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config clang-format
  # core library
  libeigen3-dev libboost-dev libboost-system-dev nlohmann-json3-dev
  libopencv-dev libopencv-contrib-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # GUI
  qtbase5-dev qtbase5-dev-tools libqt5charts5-dev libqt5svg5-dev xvfb xauth
  # firmware and hardware-in-the-loop tests
  gcc-avr avr-libc binutils-avr arduino-core-avr simavr libsimavr-dev libelf-dev socat avrdude
  # the Debian package and its test
  desktop-file-utils
  # fuzzing and sanitizers (tools/fuzz.sh, tools/sanitize.sh)
  clang libclang-rt-14-dev
)

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: run as root (it calls apt-get)" >&2
  exit 1
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
