#!/usr/bin/env bash
# Builds SkinMesh, meshes the bundled Born ion and Kirkwood sphere (examples/born-ion.pqr,
# examples/kirkwood.pqr) with `skinmesh volume --probe 0` and solves the linearised
# Poisson-Boltzmann equation on them with the dolfinx example (examples/pb_solver/), printing
# each electrostatic solvation energy next to its analytic value.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bash "$root/scripts/install-solver-deps.sh"
bash "$root/scripts/build.sh"
py=/usr/bin/python3  # Debian's interpreter, where python3-dolfinx is installed
out="$root/examples/out"
mkdir -p "$out"
for m in born-ion kirkwood; do
  "$root/build/apps/skinmesh" volume "$root/examples/$m.pqr" --probe 0 -o "$out/$m.vtu" --quiet
  echo "== $m (P2)"
  "$py" "$root/examples/pb_solver/pb_solve.py" "$out/$m.vtu" "$root/examples/$m.pqr" \
    -o "$out/$m.phi.xdmf" --json "$out/$m.pb.json"
done
"$py" - "$out" <<'PY'
import json, os, sys
sys.path.insert(0, os.path.join(os.path.dirname(sys.argv[1]), "pb_solver"))
import kirkwood
out = sys.argv[1]
analytic = {
    "born-ion": kirkwood.born_energy(1.0, 3.0),
    "kirkwood": kirkwood.kirkwood_energy([1.0, -1.0, 0.5], [[1.5, 0, 0], [-0.5, 1.2, 0.4], [0.3, -0.6, -1.3]], 3.0),
}
for m, exact in analytic.items():
    e = json.load(open(os.path.join(out, m + ".pb.json")))["energy_kj_mol"]
    print(f"{m:9s} solvation energy {e:10.3f} kJ/mol, analytic {exact:10.3f} kJ/mol, "
          f"error {(e - exact) / abs(exact) * 100:+.2f} %")
PY
echo "wrote the potentials (kT/e, for ParaView) to $out/born-ion.phi.xdmf and $out/kirkwood.phi.xdmf"
