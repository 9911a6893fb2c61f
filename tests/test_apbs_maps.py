#!/usr/bin/python3
"""The skin's dielectric maps for APBS (examples/apbs/skin_dielectric_maps) against APBS itself.

Usage: test_apbs_maps.py MAPS_TOOL

One atom at probe 0: its skin is the sphere of its radius, which is also APBS's own molecular
surface at srad 0, so the energy APBS solves on our maps must be the one it solves on its own
surface, to the last printed digit. A map off by half a cell (the staggering APBS reads the x, y
and z maps with) moves the energy by several percent at this spacing: 8.5 % for the x map.
Exit code 77 (a skip for CTest) only when `apbs` is missing.
"""
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STUDY = os.path.join(ROOT, "examples", "pb_solver", "apbs_compare.py")
sys.path.insert(0, os.path.dirname(STUDY))
from apbs_compare import apbs_energy  # noqa: E402


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: test_apbs_maps.py MAPS_TOOL")
    if shutil.which("apbs") is None:
        print("SKIPPED: apbs is not installed; scripts/install-solver-deps.sh installs it", flush=True)
        sys.exit(77)
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        # An off-centre atom, so that a map transposed or shifted along one axis shows.
        pqr = os.path.join(tmp, "ion.pqr")
        with open(pqr, "w") as f:
            f.write("ATOM      1  NA  ION     1       0.700  -0.300   0.450  1.0000 3.0000\n")
        subprocess.run([sys.executable, STUDY, pqr, tmp, "--probe", "0", "--spacings", "0.7", "--surfaces",
                        "skin", "mol", "--mol-srad", "0", "--margin", "8", "--maps-tool", sys.argv[1]],
                       check=True, stdout=subprocess.DEVNULL)
        skin = apbs_energy(os.path.join(tmp, "skin-h0.7", "apbs.out"))
        mol = apbs_energy(os.path.join(tmp, "mol-h0.7", "apbs.out"))
        if skin is None or mol is None:
            sys.exit(f"FAILED: no energy in {tmp}/skin-h0.7 or mol-h0.7 apbs.out")
        print(f"APBS on the skin maps {skin:.6f} kJ/mol, on its own srad 0 surface {mol:.6f} kJ/mol")
        if abs(skin - mol) > 1e-6 * abs(mol):
            failures.append(f"energies differ: maps {skin}, srfm mol {mol}")
        # The Born energy of a +1 charge in a 3 A sphere, eps 1 in 78.54: -228.61 kJ/mol; APBS at
        # this spacing is within a few percent of it, which a map of the wrong region is not.
        if not -240.0 < skin < -215.0:
            failures.append(f"energy {skin} kJ/mol is not near the Born energy -228.61")
    for f in failures:
        print("FAILED:", f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
