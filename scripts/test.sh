#!/usr/bin/env bash
# Builds SkinMesh and runs the whole test suite (GoogleTest and the Poisson-Boltzmann example's
# Python tests, through CTest); then the fast suites under ASan and UBSan (scripts/test-asan.sh)
# and the molecule readers' fuzz targets (scripts/fuzz.sh). SKINMESH_SKIP_SANITIZERS=1 skips
# those two, e.g. for a quick local run.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bash "$root/scripts/install-solver-deps.sh"  # dolfinx for the Poisson-Boltzmann example tests
bash "$root/scripts/build.sh"
jobs="$(nproc 2>/dev/null || echo 2)"
(cd "$root/build" && ctest --output-on-failure -j "$jobs")
if [ "${SKINMESH_SKIP_SANITIZERS:-0}" = 1 ]; then
  echo "test: SKINMESH_SKIP_SANITIZERS=1, sanitizer suites and fuzzing skipped" >&2
  exit 0
fi
bash "$root/scripts/test-asan.sh"
bash "$root/scripts/fuzz.sh"
