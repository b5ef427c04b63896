#!/usr/bin/env bash
# Installs every system package Sextant needs, from Debian (bookworm), and the npm packages of
# the tests' MCAP reader (tests/mcap) and of the view's page (web/), each pinned by its
# package-lock.json. Idempotent and
# non-interactive: packages already present are left alone.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config git
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools default-jre-headless
  libeigen3-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libsuitesparse-dev
  libzstd-dev libdeflate-dev  # run.mcap: zstd chunks, CRC-32 (docs/recording.md)
  nodejs npm  # the tests' MCAP reader (tests/mcap), web/'s three.js and uPlot, the view's clients
  python3 python3-matplotlib python3-numpy python3-yaml
  pybind11-dev python3-dev python3-pytest  # the Python module and its tests (docs/python.md)
  iproute2 nftables procps
  openssl  # the credentials of run --secure and security init (docs/security.md)
  libssl-dev  # libcrypto: every process's check of its credentials (docs/security.md)
  dpkg-dev file  # cpack -G DEB: dpkg-shlibdeps, and file to find the programs
  help2man  # the manual pages, made from the programs' --help at build time
  lintian  # Debian's checker of the packages (test install.deb)
  clang-14 libclang-rt-14-dev  # the sanitizer and libFuzzer build of .ci/run (docs/security.md)
  libboost-dev chromium  # sextant view: Boost.Beast (1.74), and the headless browser of its tests
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

# Node.js may come from elsewhere than Debian (NodeSource, nvm): a working node and npm will do.
if command -v node >/dev/null && command -v npm >/dev/null; then
  kept=()
  for p in "${missing[@]}"; do [ "$p" = nodejs ] || [ "$p" = npm ] || kept+=("$p"); done
  missing=("${kept[@]}")
fi

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
else
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# The tests read run.mcap with the MCAP project's own reader (tests/mcap/package-lock.json).
if [ ! -d tests/mcap/node_modules ] || [ tests/mcap/package-lock.json -nt tests/mcap/node_modules ]; then
  echo "install-deps: npm ci --prefix tests/mcap"
  npm ci --prefix tests/mcap --no-audit --no-fund
fi

# The npm packages of web/, exactly as package-lock.json pins them (docs/view.md).
web="$(cd "$(dirname "$0")/.." && pwd)/web"
if ! cmp -s "$web/package-lock.json" "$web/node_modules/.package-lock.json.installed" 2>/dev/null; then
  echo "install-deps: npm ci in web/"
  (cd "$web" && npm ci --no-audit --no-fund --loglevel=error)
  cp "$web/package-lock.json" "$web/node_modules/.package-lock.json.installed"
else
  echo "install-deps: web/node_modules matches web/package-lock.json"
fi
