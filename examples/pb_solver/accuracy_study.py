#!/usr/bin/python3
"""Accuracy of the Poisson-Boltzmann example on SkinMesh meshes against analytic energies.

Usage: accuracy_study.py SKINMESH_BINARY OUT_FOLDER [--epsilons 0.18 0.12 0.08]
                         [--backends tetgen cgal] [--degrees 1 2] [--orders 1 2]

Meshes the Born ion (examples/born-ion.pqr) and the Kirkwood sphere (examples/kirkwood.pqr)
with `skinmesh volume --epsilon E --gamma 5E/6 --probe 0 --backend B --order O` (gamma in the
defaults' ratio 0.15 / 0.18; order 2 = curved ten-node tets), solves each at every degree and
prints a Markdown table: error = (E - E_analytic) / |E_analytic|, so negative is an energy
too negative (the inscribed polyhedron is a smaller sphere); "vs volume sphere" is the same
against the analytic energy of the sphere with the mesh's molecule volume (as the solver
integrates it, curved cells included), which leaves the solver's error without most of the
geometric one.
"""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import kirkwood  # noqa: E402
from study_table import print_table, progress  # noqa: E402

EXAMPLES = os.path.dirname(HERE)
CASES = {
    "born-ion": lambda a: kirkwood.born_energy(1.0, a),
    "kirkwood": lambda a: kirkwood.kirkwood_energy(
        [1.0, -1.0, 0.5], [[1.5, 0, 0], [-0.5, 1.2, 0.4], [0.3, -0.6, -1.3]], a),
}


def volume_radius(result):
    """Radius of the sphere with the volume of the mesh's region 1, from pb_solve's result."""
    import math
    return (3.0 * result["region_volume_A3"]["1"] / (4.0 * math.pi)) ** (1.0 / 3.0)


def study_row(args, name, exact_fn, pqr, backend, order, eps):
    """Mesh one case, solve it at every degree, and return its table row."""
    exact = exact_fn(3.0)
    suffix = "" if order == 1 else f"-o{order}"
    vtu = os.path.join(args.out, f"{name}-{backend}-{eps:g}{suffix}.vtu")
    # gamma in the defaults' ratio to epsilon (0.15 / 0.18), inside gamma <= eps / (1 + eps).
    gamma = round(eps * 0.15 / 0.18, 6)
    if not (args.reuse and os.path.exists(vtu)):
        subprocess.run([args.skinmesh, "volume", pqr, "--probe", "0", "--epsilon", str(eps),
                        "--gamma", str(gamma), "--backend", backend, "--order", str(order), "-o", vtu, "--quiet"],
                       stdout=subprocess.DEVNULL, check=True)
    results = []
    for d in args.degrees:
        js = vtu[:-4] + f".p{d}.json"
        if not (args.reuse and os.path.exists(js)):
            subprocess.run([sys.executable, os.path.join(HERE, "pb_solve.py"), vtu, pqr,
                            "--degree", str(d), "--json", js], check=True, stdout=subprocess.DEVNULL)
        with open(js) as f:
            results.append(json.load(f))
    a = volume_radius(results[0])
    own = exact_fn(a)
    cells = []
    for r in results:
        e = r["energy_kj_mol"]
        cells += [f"{e:.3f}", f"{(e - exact) / abs(exact) * 100:+.3f}",
                  f"{(e - own) / abs(own) * 100:+.3f}", str(r["dofs"]), f"{r['seconds']['total']:.1f}"]
    r = results[-1]
    return ([name, backend, str(order), f"{eps:g}", str(r["surface_triangles"]), str(r["tets"])] + cells +
            [f"{exact:.3f}", f"{a:.4f}"])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("skinmesh")
    ap.add_argument("out")
    ap.add_argument("--epsilons", nargs="+", type=float, default=[0.18, 0.12, 0.08])
    ap.add_argument("--backends", nargs="+", default=["tetgen", "cgal"])
    ap.add_argument("--degrees", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--orders", nargs="+", type=int, default=[1],
                    help="geometric orders of the meshes: 1 linear, 2 curved (skinmesh volume --order 2)")
    ap.add_argument("--reuse", action="store_true", help="keep meshes and results already in OUT_FOLDER")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    head = ["molecule", "backend", "order", "epsilon", "surface triangles", "tets"]
    for d in args.degrees:
        head += [f"P{d} (kJ/mol)", f"P{d} error (%)", f"P{d} vs volume sphere (%)", f"P{d} dofs",
                 f"P{d} solve (s)"]
    head += ["analytic (kJ/mol)", "volume radius (A)"]
    rows = []
    for name, exact_fn in CASES.items():
        pqr = os.path.join(EXAMPLES, name + ".pqr")
        for backend in args.backends:
            for order in args.orders:
                for eps in args.epsilons:
                    rows.append(study_row(args, name, exact_fn, pqr, backend, order, eps))
                    progress(rows[-1])
    print_table(head, rows)


if __name__ == "__main__":
    main()
