#!/usr/bin/env bash
# Installs the Debian packages the test suites need, only those missing, only when root.
#   scripts/install-system-packages.sh           what `make test` needs
#   (--bench is accepted and adds nothing: the benchmarks' qemu-system-arm is a test package now)
set -euo pipefail

needed=(
  chromium                  # browser tests (driven by playwright-core, never a downloaded browser)
  postgresql                # the throwaway PostgreSQL cluster the server tests start
  gcc-arm-none-eabi         # cross-build of the firmware core for the Cortex-M4F
  libnewlib-arm-none-eabi   # its C library
  libstdc++-arm-none-eabi-newlib  # its C++ headers (<optional>, <cstdint>...): a fresh machine lacks them
  cmake g++ libgtest-dev    # host build and tests of the firmware core
  caddy                     # the browser suite's HTTPS journey through a reverse proxy; deploy/Caddyfile check
  libnss3-tools             # certutil: Chromium in the browser suite trusts the journeys' local CAs
  iproute2                  # `ip`: the TLS tests compare the certificate with this machine's addresses
  qemu-system-arm           # cpp-cross runs the core's image on a Cortex-M4F (fault and stack check); the device benches count instructions
)
# scripts/suite-needs.sh names, per suite, which of these provides a missing tool or header.
missing=()
for pkg in "${needed[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
[ ${#missing[@]} -eq 0 ] && exit 0

if [ "$(id -u)" -ne 0 ]; then
  echo "missing system packages: ${missing[*]}; run: sudo apt-get install ${missing[*]}" >&2
  exit 1
fi
echo "installing system packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
