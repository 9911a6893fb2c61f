#!/usr/bin/python3
"""A protein's solvation energy: APBS finite differences against the finite-element example.

Usage: apbs_compare.py PQR OUT_FOLDER [--probe 1.4] [--spacings 0.5 0.35 0.25]
                       [--surfaces skin mol] [--skinmesh BINARY --epsilons 0.18 0.12
                        --orders 1 2 --degrees 1 2]

APBS (Debian `apbs`, mg-manual, linearised PB, no ions, multiple Debye-Hueckel boundary,
cubic B-spline charges) solves each grid spacing on one box of the molecule's extent plus
--margin on every side, the solvated problem minus the homogeneous eps_in one. Its dielectric
boundary is, per --surfaces:
  skin  the skin surface skinmesh meshes (same --probe), as maps written by
        examples/apbs/skin_dielectric_maps and read with `usemap diel`, so that both solvers
        see the same surface;
  mol   APBS's own molecular surface (srfm mol, srad --mol-srad, 1.4), what APBS users
        usually take; at srad 0 and probe 0 a single atom's is the skin's sphere.
With --skinmesh the script also meshes the molecule (`skinmesh volume --probe P --epsilon E
--order O`, gamma in the defaults' ratio) and solves it with pb_solve.py at each degree.
Prints one Markdown table; energies in kJ/mol, the same physical constants on both sides. A
finite-element row gives the energy with the analytic reference problem and, beside it, with
the homogeneous problem solved on the same mesh (pb_solve.py --reference). Meshes, solves and
APBS runs already in OUT_FOLDER are read instead of run again.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from study_table import print_table, progress  # noqa: E402


def read_pqr(path):
    """Atom positions and radii (whitespace-separated PQR: the last five fields)."""
    atoms = []
    try:
        with open(path) as f:
            for lineno, line in enumerate(f, 1):
                if line.startswith(("ATOM", "HETATM")):
                    t = line.split()
                    try:
                        atoms.append(([float(v) for v in t[-5:-2]], float(t[-1])))
                    except (ValueError, IndexError):
                        sys.exit(f"apbs_compare: {path}:{lineno}: expected 'x y z charge radius' at the end")
    except OSError as e:
        sys.exit(f"apbs_compare: {path}: cannot read: {e.strerror}")
    if not atoms:
        sys.exit(f"apbs_compare: {path}: no ATOM or HETATM records")
    return atoms


def apbs_grid(atoms, probe, margin, h):
    """dime (n = 32 c + 1: multigrid with nlev 4), glen and gcent of a box with spacing h."""
    reach = max(r for _, r in atoms) * math.sqrt(2.0) + probe * math.sqrt(2.0) + margin
    lo = [min(p[a] for p, _ in atoms) - reach for a in range(3)]
    hi = [max(p[a] for p, _ in atoms) + reach for a in range(3)]
    dime = [32 * math.ceil((hi[a] - lo[a]) / h / 32.0) + 1 for a in range(3)]
    glen = [(n - 1) * h for n in dime]
    gcent = [0.5 * (lo[a] + hi[a]) for a in range(3)]
    return dime, glen, gcent


def run(command, log, cwd):
    """Runs a command with its output in log; returns (seconds, peak resident MB)."""
    start = time.time()
    with open(log, "w") as out:
        proc = subprocess.Popen(command, stdout=out, stderr=subprocess.STDOUT, cwd=cwd)
        _, status, usage = os.wait4(proc.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"apbs_compare: {' '.join(command)} failed, see {log}")
    return time.time() - start, usage.ru_maxrss / 1024.0


ELEC = """elec name {name}
  mg-manual
  dime {dime}
  glen {glen}
  gcent {gcent}
  mol 1
  lpbe
  bcfl mdh
  pdie {eps_in}
  sdie {sdie}
  srfm mol
  srad {srad}
  swin 0.3
  sdens 10.0
  chgm spl2
  temp {temp}
{usemap}  calcenergy total
  calcforce no
end
"""


def apbs_energy(out_file):
    """APBS's printed solvated-minus-reference energy (kJ/mol), or None."""
    if not os.path.exists(out_file):
        return None
    with open(out_file) as f:
        for line in f:
            if "Global net ELEC energy" in line:
                return float(line.split("=")[1].split()[0])
    return None


def apbs_row(args, atoms, surface, h):
    """One APBS solve (solvated minus reference) at spacing h; returns the table row. A solve
    already in OUT (its apbs.out and usage) is read, not run again."""
    dime, glen, gcent = apbs_grid(atoms, args.probe, args.margin, h)
    tag = f"{surface}-h{h:g}"
    work = os.path.join(args.out, tag)
    usage = os.path.join(work, "usage.json")
    label = "APBS, skin maps" if surface == "skin" else f"APBS, srfm mol srad {args.mol_srad:g}"
    energy = apbs_energy(os.path.join(work, "apbs.out"))
    if energy is None or not os.path.exists(usage):
        os.makedirs(work, exist_ok=True)
        energy, seconds, peak = apbs_solve(args, surface, work, dime, glen, gcent)
        with open(usage, "w") as f:
            json.dump({"seconds": seconds, "peak_mb": peak}, f)
    with open(usage) as f:
        used = json.load(f)
    return [label, f"h {h:g} A", "x".join(map(str, dime)), "", f"{energy:.1f}", "",
            f"{used['seconds']:.0f}", f"{used['peak_mb']:.0f}"]


def apbs_solve(args, surface, work, dime, glen, gcent):
    """Writes the maps (skin) and APBS's input in work, runs APBS; (energy, seconds, peak MB)."""
    fmt = lambda v: " ".join(f"{x:.6f}" if isinstance(x, float) else str(x) for x in v)
    read = f"  mol pqr {os.path.abspath(args.pqr)}\n"
    usemap = ""
    map_seconds = 0.0
    if surface == "skin":
        map_seconds, _ = run([args.maps_tool, os.path.abspath(args.pqr), "--probe", str(args.probe),
                              "--dime", *map(str, dime), "--glen", *(f"{x:.10g}" for x in glen),
                              "--gcent", *(f"{x:.10g}" for x in gcent), "--eps-in", str(args.eps_in),
                              "--eps-out", str(args.eps_out), "-o", "skin"], os.path.join(work, "maps.log"), work)
        read += "  diel dx skin-x.dx skin-y.dx skin-z.dx\n"
        usemap = "  usemap diel 1\n"
    common = dict(dime=fmt(dime), glen=fmt(glen), gcent=fmt(gcent), eps_in=args.eps_in, temp=args.temperature,
                  srad=args.mol_srad if surface == "mol" else 0.0)
    text = ("read\n" + read + "end\n" +
            ELEC.format(name="solv", sdie=args.eps_out, usemap=usemap, **common) +
            ELEC.format(name="ref", sdie=args.eps_in, usemap="", **common) +
            "print elecEnergy solv - ref end\nquit\n")
    with open(os.path.join(work, "apbs.in"), "w") as f:
        f.write(text)
    seconds, peak = run([args.apbs, "apbs.in"], os.path.join(work, "apbs.out"), work)
    energy = apbs_energy(os.path.join(work, "apbs.out"))
    if energy is None:
        sys.exit(f"apbs_compare: no energy in {work}/apbs.out")
    if surface == "skin" and not args.keep_maps:
        for axis in "xyz":
            os.remove(os.path.join(work, f"skin-{axis}.dx"))
    return energy, seconds + map_seconds, peak


def fem_row(args, eps, order, degree):
    """skinmesh volume + pb_solve.py at one epsilon, geometric order and degree."""
    suffix = "" if order == 1 else f"-o{order}"
    vtu = os.path.join(args.out, f"fem-{eps:g}{suffix}.vtu")
    if not os.path.exists(vtu):
        gamma = round(eps * 0.15 / 0.18, 6)
        run([args.skinmesh, "volume", os.path.abspath(args.pqr), "--probe", str(args.probe), "--epsilon", str(eps),
             "--gamma", str(gamma), "--order", str(order), "-o", vtu, "--quiet"],
            vtu[:-4] + ".mesh.log", args.out)
    js = vtu[:-4] + f".p{degree}.json"
    usage = js[:-5] + ".usage.json"
    if not os.path.exists(js):
        seconds, peak = run([sys.executable, os.path.join(HERE, "pb_solve.py"), vtu, os.path.abspath(args.pqr), "--degree",
             str(degree), "--eps-in", str(args.eps_in), "--eps-out", str(args.eps_out), "--json", js] +
            (["--quadrature-degree", str(args.quadrature_degree)] if args.quadrature_degree else []),
            js[:-5] + ".log", args.out)
        with open(usage, "w") as f:
            json.dump({"seconds": seconds, "peak_mb": peak}, f)
    with open(js) as f:
        r = json.load(f)
    with open(usage) as f:
        used = json.load(f)
    kind = "curved" if order == 2 else "flat"
    return [f"FEM P{degree}, {kind}", f"epsilon {eps:g}", f"{r['tets']} tets", str(r["dofs"]),
            f"{r['energy_analytic_reference_kj_mol']:.1f}", f"{r['energy_mesh_reference_kj_mol']:.1f}",
            f"{used['seconds']:.0f}", f"{used['peak_mb']:.0f}"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("pqr")
    ap.add_argument("out")
    ap.add_argument("--probe", type=float, default=1.4, help="skin probe radius (1.4, skinmesh's default)")
    ap.add_argument("--spacings", nargs="*", type=float, default=[0.5, 0.35, 0.25],
                    help="APBS grid spacings (A); none: only the finite-element rows")
    ap.add_argument("--surfaces", nargs="+", choices=("skin", "mol"), default=["skin", "mol"])
    ap.add_argument("--mol-srad", type=float, default=1.4, help="APBS's probe radius for --surfaces mol (1.4)")
    ap.add_argument("--margin", type=float, default=12.0, help="solvent beyond the skin balls (A, 12)")
    ap.add_argument("--eps-in", type=float, default=1.0)
    ap.add_argument("--eps-out", type=float, default=78.54)
    ap.add_argument("--temperature", type=float, default=298.15)
    ap.add_argument("--apbs", default="apbs")
    ap.add_argument("--maps-tool", default=os.path.join(os.path.dirname(os.path.dirname(HERE)), "build", "examples",
                                                        "apbs", "skin_dielectric_maps"))
    ap.add_argument("--keep-maps", action="store_true", help="keep the dielectric maps (hundreds of MB)")
    ap.add_argument("--skinmesh", help="also mesh and solve with the finite-element example")
    ap.add_argument("--epsilons", nargs="+", type=float, default=[0.18, 0.12])
    ap.add_argument("--orders", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--degrees", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--quadrature-degree", type=int, help="pb_solve.py's --quadrature-degree (its default)")
    args = ap.parse_args()
    # The tools run inside the output folder: paths the user gave relative to here stay valid.
    args.out = os.path.abspath(args.out)
    if args.skinmesh:
        args.skinmesh = os.path.abspath(args.skinmesh)
    args.maps_tool = os.path.abspath(args.maps_tool)
    os.makedirs(args.out, exist_ok=True)
    atoms = read_pqr(args.pqr)
    rows = []
    for surface in args.surfaces:
        for h in args.spacings:
            rows.append(apbs_row(args, atoms, surface, h))
            progress(rows[-1])
    if args.skinmesh:
        for order in args.orders:
            for eps in args.epsilons:
                for degree in args.degrees:
                    rows.append(fem_row(args, eps, order, degree))
                    progress(rows[-1])
    head = ["solver", "resolution", "grid / mesh", "dofs", "energy (kJ/mol)", "FEM, mesh reference (kJ/mol)",
            "time (s)", "peak (MB)"]
    print_table(head, rows)


if __name__ == "__main__":
    main()
