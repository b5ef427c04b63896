#!/usr/bin/env bash
# Installs every system package Sextant needs, from Debian (bookworm). Idempotent and
# non-interactive: packages already present are left alone.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools default-jre-headless
  libeigen3-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libsuitesparse-dev
  python3 python3-matplotlib python3-numpy python3-yaml
  iproute2 nftables procps
  openssl  # the credentials of run --secure and security init (docs/security.md)
  libssl-dev  # libcrypto: every process's check of its credentials (docs/security.md)
  dpkg-dev file  # cpack -G DEB: dpkg-shlibdeps, and file to find the programs
  help2man  # the manual pages, made from the programs' --help at build time
  lintian  # Debian's checker of the packages (test install.deb)
  clang-14 libclang-rt-14-dev  # the sanitizer and libFuzzer build of .ci/run (docs/security.md)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
