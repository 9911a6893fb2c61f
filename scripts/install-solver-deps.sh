#!/usr/bin/env bash
# Installs the Debian packages of the Poisson-Boltzmann example (examples/pb_solver/): FEniCSx's
# dolfinx 0.5 with its Python bindings, VTK's Python reader (which the solver reads meshes with) and
# meshio (the converter the mesh conventions name, for users), and APBS, the finite-difference
# solver the accuracy study compares against (examples/pb_solver/apbs_compare.py). Idempotent and non-interactive like
# install-deps.sh: packages already present are skipped.
set -euo pipefail

PACKAGES=(
  python3-dolfinx
  python3-meshio
  python3-numpy
  python3-vtk9
  apbs
)

bash "$(dirname "$0")/apt-install.sh" install-solver-deps "${PACKAGES[@]}"
