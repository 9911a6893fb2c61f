#!/usr/bin/env bash
# Builds SkinMesh and runs the whole test suite (GoogleTest and the Poisson-Boltzmann example's
# Python tests, through CTest).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bash "$root/scripts/install-solver-deps.sh"  # dolfinx for the Poisson-Boltzmann example tests
bash "$root/scripts/build.sh"
jobs="$(nproc 2>/dev/null || echo 2)"
cd "$root/build"
ctest --output-on-failure -j "$jobs"
