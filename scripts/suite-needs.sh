#!/usr/bin/env bash
# Checks that the system tools and headers one suite needs are there, and names the Debian
# package that provides each missing one:   scripts/suite-needs.sh SUITE   (exit 1 if any is missing)
# scripts/install-system-packages.sh installs all of them; keep the two lists in step.
set -uo pipefail
suite="${1:?usage: suite-needs.sh SUITE}"
missing=()

need_cmd() {  # command package
  command -v "$1" >/dev/null 2>&1 || missing+=("$1 (apt-get install $2)")
}
need_glob() {  # what pattern package
  compgen -G "$2" >/dev/null || missing+=("$1 (apt-get install $3)")
}
need_cross_header() {  # header package: can the Arm cross compiler find it?
  command -v arm-none-eabi-g++ >/dev/null 2>&1 || return 0  # reported by need_cmd already
  printf '#include <%s>\n' "$1" | arm-none-eabi-g++ -x c++ -std=c++17 -fsyntax-only - >/dev/null 2>&1 ||
    missing+=("<$1> for arm-none-eabi-g++ (apt-get install $2)")
}

case "$suite" in
  python)
    need_glob "PostgreSQL's initdb" "/usr/lib/postgresql/*/bin/initdb" postgresql
    need_cmd ip iproute2          # test_tls reads this machine's addresses with it
    need_cmd caddy caddy          # test_compose validates deploy/Caddyfile
    ;;
  typescript | conformance)
    need_cmd node nodejs
    ;;
  cpp-host)
    need_cmd cmake cmake
    need_cmd g++ g++
    need_glob "GoogleTest headers" "/usr/include/gtest/gtest.h" libgtest-dev
    ;;
  cpp-cross | arduino-sdk)
    need_cmd arm-none-eabi-g++ gcc-arm-none-eabi
    need_cross_header stdint.h libnewlib-arm-none-eabi
    need_cross_header optional libstdc++-arm-none-eabi-newlib
    [ "$1" = cpp-cross ] && need_cmd qemu-system-arm qemu-system-arm
    ;;
  browser)
    need_cmd chromium chromium
    need_glob "PostgreSQL's initdb" "/usr/lib/postgresql/*/bin/initdb" postgresql
    need_cmd caddy caddy          # the TLS journey through a reverse proxy
    need_cmd certutil libnss3-tools  # Chromium trusts the journeys' CAs through an NSS database
    need_cmd cmake cmake
    need_cmd g++ g++
    ;;
  browser-bt)
    need_cmd chromium chromium
    need_cmd cmake cmake
    need_cmd g++ g++
    ;;
  *)
    ;;  # a suite with no system needs listed here yet: nothing to check

esac

if [ ${#missing[@]} -gt 0 ]; then
  echo "$suite: missing on this machine (scripts/install-system-packages.sh installs them as root):" >&2
  printf '  %s\n' "${missing[@]}" >&2
  exit 1
fi
