#!/usr/bin/env bash
# Installs the Debian packages of the Poisson-Boltzmann example (examples/pb_solver/): FEniCSx's
# dolfinx 0.5 with its Python bindings, VTK's Python reader (which the solver reads meshes with) and
# meshio (the converter the mesh conventions name, for users). Idempotent and non-interactive like
# install-deps.sh: packages already present are skipped.
set -euo pipefail

PACKAGES=(
  python3-dolfinx
  python3-meshio
  python3-numpy
  python3-vtk9
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-solver-deps: all ${#PACKAGES[@]} packages present" >&2
  exit 0
fi

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install-solver-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
