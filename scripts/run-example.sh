#!/usr/bin/env bash
# Builds SkinMesh and runs the main job on the bundled example molecule (examples/2lzt.pqr):
# the skin model and its topology, then the RUB surface mesh with its quality report.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bash "$root/scripts/build.sh"
out="$root/examples/out"
mkdir -p "$out"
"$root/build/apps/skinmesh" info "$root/examples/2lzt.pqr"
"$root/build/apps/skinmesh" surface "$root/examples/2lzt.pqr" -o "$out/2lzt.vtp" --report "$out/2lzt.surface.json"
echo "wrote $out/2lzt.vtp and $out/2lzt.surface.json"
