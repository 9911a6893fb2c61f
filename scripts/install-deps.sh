#!/usr/bin/env bash
# Installs the Debian packages SkinMesh builds and tests with. Idempotent and non-interactive:
# packages already present are skipped, so a second run costs a dpkg query and nothing else.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  libtet1.5-dev
  libgmsh-dev
  tao-pegtl-dev
  libeigen3-dev
  libvtk9-dev
  libgtest-dev libgmock-dev
  gemmi-dev zlib1g-dev
  libcli11-dev
  nlohmann-json3-dev
  libbenchmark-dev
  libtbb-dev
  robin-map-dev
  clang libclang-rt-dev  # libFuzzer and the sanitizer runtimes of the reader fuzz targets
  ninja-build            # builds the sanitizer suites in parallel (make serialises the targets)
)

bash "$(dirname "$0")/apt-install.sh" install-deps "${PACKAGES[@]}"
