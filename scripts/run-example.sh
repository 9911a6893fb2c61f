#!/usr/bin/env bash
# Builds SkinMesh and runs the main job on the bundled example molecule (examples/2lzt.pqr).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bash "$root/scripts/build.sh"
mkdir -p "$root/examples/out"
"$root/build/apps/skinmesh" info "$root/examples/2lzt.pqr"
