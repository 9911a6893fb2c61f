#!/usr/bin/env bash
# Builds SkinMesh and runs the main job on the bundled example molecule (examples/2lzt.pqr):
# the skin model and its topology, the RUB surface mesh with its quality report, then the
# tetrahedral volume mesh (default backend rub) with its report.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bash "$root/scripts/build.sh"
out="$root/examples/out"
mkdir -p "$out"
"$root/build/apps/skinmesh" info "$root/examples/2lzt.pqr"
"$root/build/apps/skinmesh" surface "$root/examples/2lzt.pqr" -o "$out/2lzt.vtp" --report "$out/2lzt.surface.json"
"$root/build/apps/skinmesh" volume "$root/examples/2lzt.pqr" -o "$out/2lzt.vtu" --report "$out/2lzt.volume.json"
echo "wrote $out/2lzt.vtp, $out/2lzt.surface.json, $out/2lzt.vtu (with $out/2lzt.boundary.vtp) and $out/2lzt.volume.json"
