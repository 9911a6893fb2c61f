#!/usr/bin/python3
"""The Poisson-Boltzmann example solver (examples/pb_solver/) on meshes `skinmesh volume` writes.

Usage: test_pb_solver.py SKINMESH_BINARY [unittest arguments, e.g. BornIon]

The energies are held against the analytic ones twice: against the sphere of radius 3 A (the
mesh's discretisation error included, bound from the measured error with a margin) and against
the sphere of the mesh's own molecule volume, where only the solver's error is left (the
inscribed polyhedron is smaller than the sphere, which is what the first error mostly is).
Exit code 77 (a skip for CTest) only when dolfinx cannot be imported; that is printed.
"""
import math
import os
import subprocess
import sys
import tempfile
import unittest

try:
    import numpy as np
    import dolfinx  # noqa: F401
    import vtk  # noqa: F401
except ImportError as missing:
    print(f"SKIPPED: {sys.executable} cannot import numpy, dolfinx or vtk ({missing}); "
          f"scripts/install-solver-deps.sh installs them", flush=True)
    sys.exit(77)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SOLVER = os.path.join(ROOT, "examples", "pb_solver", "pb_solve.py")
EXAMPLES = os.path.join(ROOT, "examples")
sys.path.insert(0, os.path.join(ROOT, "examples", "pb_solver"))
import kirkwood  # noqa: E402

SKINMESH = None
KIRKWOOD_Q = [1.0, -1.0, 0.5]
KIRKWOOD_X = [[1.5, 0.0, 0.0], [-0.5, 1.2, 0.4], [0.3, -0.6, -1.3]]


def run(cmd, **kw):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def mesh(pqr, folder, name, *extra):
    vtu = os.path.join(folder, name + ".vtu")
    p = run([SKINMESH, "volume", pqr, "--probe", "0", "-o", vtu, "--quiet", *extra])
    if p.returncode != 0:
        raise AssertionError(f"skinmesh volume failed ({p.returncode}): {p.stderr}")
    return vtu


def solve(vtu, pqr, *extra):
    import json
    out = vtu + ".result.json"
    p = run([sys.executable, SOLVER, vtu, pqr, "--json", out, *extra])
    if p.returncode != 0:
        raise AssertionError(f"pb_solve failed ({p.returncode}): {p.stderr}")
    with open(out) as f:
        return json.load(f)


def molecule_radius(vtu):
    """Radius of the sphere with the volume of the region-1 tets."""
    import vtk
    import vtk.util.numpy_support as ns
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(vtu)
    r.Update()
    g = r.GetOutput()
    x = ns.vtk_to_numpy(g.GetPoints().GetData())
    c = ns.vtk_to_numpy(g.GetCells().GetConnectivityArray()).reshape(-1, 4)
    reg = ns.vtk_to_numpy(g.GetCellData().GetArray("region"))
    t = x[c[reg == 1]]
    vol = np.sum(np.abs(np.einsum("ij,ij->i", t[:, 1] - t[:, 0],
                                  np.cross(t[:, 2] - t[:, 0], t[:, 3] - t[:, 0])))) / 6.0
    return (3.0 * vol / (4.0 * math.pi)) ** (1.0 / 3.0)


def check_energy(test, label, r, exact, own, a_mesh, bound_sphere, bound_mesh_sphere):
    """Prints the solver's energy against the analytic one for the 3 A sphere (exact) and for the
    sphere of the mesh's molecule volume (own, radius a_mesh), and holds it within both bounds."""
    e = r["energy_kj_mol"]
    print(f"{label}: {e:.3f} kJ/mol, analytic {exact:.3f} ({(e - exact) / abs(exact) * 100:+.3f} %), "
          f"on the mesh's volume radius {a_mesh:.4f} A {own:.3f} ({(e - own) / abs(own) * 100:+.3f} %), "
          f"{r['dofs']} dofs, {r['seconds']['total']:.1f} s")
    test.assertLess(abs(e - exact), bound_sphere * abs(exact))
    test.assertLess(abs(e - own), bound_mesh_sphere * abs(own))


class Scratch(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls._tmp = tempfile.TemporaryDirectory(prefix="skinmesh_pb_")
        cls.dir = cls._tmp.name

    @classmethod
    def tearDownClass(cls):
        cls._tmp.cleanup()


class KirkwoodSeries(unittest.TestCase):
    def test_self_check(self):
        p = run([sys.executable, os.path.join(ROOT, "examples", "pb_solver", "kirkwood.py")])
        self.assertEqual(p.returncode, 0, p.stderr)


class BornIon(Scratch):
    """One charge +1 in a ball of radius 3 A (probe 0 puts the skin on the ball)."""

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.pqr = os.path.join(EXAMPLES, "born-ion.pqr")
        cls.vtu = mesh(cls.pqr, cls.dir, "born")
        cls.a_mesh = molecule_radius(cls.vtu)

    def check(self, degree, bound_sphere, bound_mesh_sphere):
        r = solve(self.vtu, self.pqr, "--degree", str(degree))
        self.assertEqual(r["surface_triangles"], 870)
        check_energy(self, f"Born P{degree}", r, kirkwood.born_energy(1.0, 3.0),
                     kirkwood.born_energy(1.0, self.a_mesh), self.a_mesh, bound_sphere, bound_mesh_sphere)

    def test_p2_within_half_a_percent(self):
        # Measured (2026-12-20, rub): -229.706 kJ/mol, -0.479 % of -228.611; -0.028 % of the volume sphere's.
        self.check(2, 0.005, 0.001)

    def test_p1(self):
        # Measured: -228.689 (-0.03 %); +0.42 % of the volume sphere's (P1's own error, opposite sign).
        self.check(1, 0.005, 0.008)

    def test_homogeneous_dielectric_gives_zero(self):
        # The same problem twice on the same mesh: exactly zero with the mesh reference; with the
        # analytic one the discretisation error of the eps_in problem shows (P2, measured -0.054 kJ/mol).
        r = solve(self.vtu, self.pqr, "--degree", "2", "--eps-out", "1")
        self.assertLess(abs(r["energy_mesh_reference_kj_mol"]), 1e-6)
        self.assertLess(abs(r["energy_kj_mol"]), 0.001 * abs(kirkwood.born_energy(1.0, 3.0)))

    def test_salt_lowers_the_energy(self):
        # Debye-Hueckel ions outside a Born ion add -q^2 kappa / (2 eps_out (1 + kappa a)).
        r = solve(self.vtu, self.pqr, "--degree", "2", "--ionic-strength", "0.15")
        k = r["kappa_per_A"]
        self.assertAlmostEqual(k, 1.0 / 7.85, delta=0.01 / 7.85 * 1.0 + 0.002)
        base = kirkwood.born_energy(1.0, self.a_mesh)
        extra = -0.5 * k / (78.54 * (1.0 + k * self.a_mesh)) * kirkwood.COULOMB_KJ_MOL_A
        self.assertLess(abs(r["energy_kj_mol"] - (base + extra)), 0.002 * abs(base + extra))


class KirkwoodSphere(Scratch):
    """Three off-centre charges in the same ball (examples/kirkwood.pqr)."""

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.pqr = os.path.join(EXAMPLES, "kirkwood.pqr")
        cls.vtu = mesh(cls.pqr, cls.dir, "kirkwood")
        cls.a_mesh = molecule_radius(cls.vtu)

    def check(self, degree, bound_sphere, bound_mesh_sphere):
        r = solve(self.vtu, self.pqr, "--degree", str(degree))
        self.assertEqual(r["charges"], 3)
        check_energy(self, f"Kirkwood P{degree}", r, kirkwood.kirkwood_energy(KIRKWOOD_Q, KIRKWOOD_X, 3.0),
                     kirkwood.kirkwood_energy(KIRKWOOD_Q, KIRKWOOD_X, self.a_mesh), self.a_mesh, bound_sphere,
                     bound_mesh_sphere)

    def test_p2(self):
        # Measured (2026-12-20, rub): -292.663 kJ/mol, -1.292 % of -288.930; +0.007 % of the volume sphere's.
        self.check(2, 0.016, 0.002)

    def test_p1(self):
        # Measured: -290.737 (-0.63 %); +0.67 % of the volume sphere's.
        self.check(1, 0.016, 0.015)


class BornIonCurved(Scratch):
    """The Born ion meshed with ten-node tets (--order 2), solved on a P2 coordinate element."""

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.pqr = os.path.join(EXAMPLES, "born-ion.pqr")
        cls.vtu = mesh(cls.pqr, cls.dir, "born2", "--order", "2")

    def test_p2_within_five_hundredths_of_a_percent(self):
        # Measured (2026-12-20, rub): -228.612 kJ/mol, -0.0004 % of the analytic energy (flat: -0.479 %);
        # molecule volume radius 3.0000 A to four decimals (flat: 2.9865 A).
        r = solve(self.vtu, self.pqr, "--degree", "2")
        e = r["energy_kj_mol"]
        exact = kirkwood.born_energy(1.0, 3.0)
        volume = r["region_volume_A3"]["1"]
        print(f"Born P2 curved: {e:.3f} kJ/mol, analytic {exact:.3f} ({(e - exact) / abs(exact) * 100:+.4f} %), "
              f"molecule volume {volume:.4f} A^3 ({(volume / (4.0 / 3.0 * math.pi * 27.0) - 1) * 100:+.4f} % of the "
              f"3 A ball), {r['dofs']} dofs, {r['seconds']['total']:.1f} s")
        self.assertEqual(r["geometry_order"], 2)
        self.assertEqual(r["surface_triangles"], 870)
        # The curved cells fill the ball: the flat mesh's molecule is 1.35 % smaller.
        self.assertLess(abs(volume / (4.0 / 3.0 * math.pi * 27.0) - 1.0), 1e-3)
        self.assertLess(abs(e - exact), 0.0005 * abs(exact))

    def test_missing_boundary_file_names_the_vtu(self):
        vtu = os.path.join(self.dir, "alone2.vtu")
        with open(self.vtu, "rb") as src, open(vtu, "wb") as dst:
            dst.write(src.read())
        p = run([sys.executable, SOLVER, vtu, self.pqr, "--degree", "1"])
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("alone2.boundary.vtu: no such file", p.stderr)


class KirkwoodCurved(Scratch):
    """The Kirkwood sphere (3 charges) with ten-node tets."""

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.pqr = os.path.join(EXAMPLES, "kirkwood.pqr")
        cls.vtu = mesh(cls.pqr, cls.dir, "kirkwood2", "--order", "2")

    def test_p2_within_a_tenth_of_a_percent(self):
        # Measured (2026-12-20, rub): -288.781 kJ/mol, +0.052 % of the analytic energy (flat: -1.292 %;
        # TetGen's finer mesh: -0.008 %).
        r = solve(self.vtu, self.pqr, "--degree", "2")
        e = r["energy_kj_mol"]
        exact = kirkwood.kirkwood_energy(KIRKWOOD_Q, KIRKWOOD_X, 3.0)
        print(f"Kirkwood P2 curved: {e:.3f} kJ/mol, analytic {exact:.3f} ({(e - exact) / abs(exact) * 100:+.4f} %), "
              f"{r['dofs']} dofs, {r['seconds']['total']:.1f} s")
        self.assertEqual(r["geometry_order"], 2)
        self.assertEqual(r["charges"], 3)
        self.assertLess(abs(e - exact), 0.001 * abs(exact))


class Refusals(Scratch):
    """Meshes that break the conventions and charges outside the molecule: exit 2, a clear line."""

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.pqr = os.path.join(EXAMPLES, "born-ion.pqr")
        cls.vtu = mesh(cls.pqr, cls.dir, "born")
        cls.vtp = cls.vtu[:-4] + ".boundary.vtp"

    def refuse(self, vtu, pqr, needle, **kw):
        p = run([sys.executable, SOLVER, vtu, pqr, "--degree", "1", *kw.get("extra", [])])
        self.assertEqual(p.returncode, 2, f"stdout {p.stdout}\nstderr {p.stderr}")
        self.assertIn(needle, p.stderr)
        self.assertEqual(p.stdout, "")

    def edited(self, name, edit_grid=None, edit_poly=None):
        """A copy of the Born mesh under NAME, its grid or boundary changed by the callables."""
        import vtk
        out_vtu = os.path.join(self.dir, name + ".vtu")
        out_vtp = os.path.join(self.dir, name + ".boundary.vtp")
        r = vtk.vtkXMLUnstructuredGridReader()
        r.SetFileName(self.vtu)
        r.Update()
        g = r.GetOutput()
        if edit_grid:
            edit_grid(g)
        w = vtk.vtkXMLUnstructuredGridWriter()
        w.SetFileName(out_vtu)
        w.SetInputData(g)
        w.Write()
        pr = vtk.vtkXMLPolyDataReader()
        pr.SetFileName(self.vtp)
        pr.Update()
        poly = pr.GetOutput()
        if edit_poly:
            poly = edit_poly(poly) or poly
        pw = vtk.vtkXMLPolyDataWriter()
        pw.SetFileName(out_vtp)
        pw.SetInputData(poly)
        pw.Write()
        return out_vtu

    @staticmethod
    def keep_triangles(keep):
        """An editor that keeps the triangles for which keep(markers) is true."""
        def edit(poly):
            import vtk
            import vtk.util.numpy_support as ns
            mk = ns.vtk_to_numpy(poly.GetCellData().GetArray("boundary"))
            tri = ns.vtk_to_numpy(poly.GetPolys().GetConnectivityArray()).reshape(-1, 3)
            sel = keep(mk)
            cells = vtk.vtkCellArray()
            for t in tri[sel]:
                cells.InsertNextCell(3, [int(v) for v in t])
            out = vtk.vtkPolyData()
            out.SetPoints(poly.GetPoints())
            out.SetPolys(cells)
            arr = ns.numpy_to_vtk(mk[sel].astype(np.int32), deep=1)
            arr.SetName("boundary")
            out.GetCellData().AddArray(arr)
            return out
        return edit

    def pqr_with(self, name, text):
        path = os.path.join(self.dir, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_missing_region(self):
        vtu = self.edited("noregion", edit_grid=lambda g: g.GetCellData().RemoveArray("region"))
        self.refuse(vtu, self.pqr, "no cell data array 'region'")

    def test_missing_boundary(self):
        vtu = self.edited("noboundary", edit_poly=lambda p: p.GetCellData().RemoveArray("boundary"))
        self.refuse(vtu, self.pqr, "no cell data array 'boundary'")

    def test_no_molecular_surface(self):
        vtu = self.edited("nosurface", edit_poly=self.keep_triangles(lambda m: m != 1))
        self.refuse(vtu, self.pqr, "no molecular-surface triangles")

    def test_open_interface(self):
        def keep(m):
            sel = np.ones(len(m), dtype=bool)
            sel[np.flatnonzero(m == 1)[:3]] = False
            return sel
        vtu = self.edited("open", edit_poly=self.keep_triangles(keep))
        self.refuse(vtu, self.pqr, "open molecular surface")

    def test_markers_against_regions(self):
        def relabel(poly):
            import vtk.util.numpy_support as ns
            mk = ns.vtk_to_numpy(poly.GetCellData().GetArray("boundary"))
            mk[np.flatnonzero(mk == 1)[:10]] = 3  # cavity surface where the regions say bulk solvent
        vtu = self.edited("relabelled", edit_poly=relabel)
        self.refuse(vtu, self.pqr, "markers disagree with the regions")

    def test_charge_in_solvent(self):
        pqr = self.pqr_with("solvent.pqr", "ATOM      1  I   ION     1   0.0 0.0 0.0 1.0 3.0\r\n"
                                           "ATOM      2  I   ION     1   6.0 0.0 0.0 -1.0 1.0\r\n")
        self.refuse(self.vtu, pqr, "solvent.pqr:2: charge at (6, 0, 0) lies in region 2")

    def test_charge_outside_the_mesh(self):
        pqr = self.pqr_with("far.pqr", "ATOM      1  I   ION     1   100.0 0.0 0.0 1.0 3.0\n")
        self.refuse(self.vtu, pqr, "far.pqr:1: charge at (100, 0, 0) lies outside the mesh")

    def test_garbled_pqr(self):
        pqr = self.pqr_with("bad.pqr", "REMARK x\nATOM      1  I   ION     1   0.0 zero 0.0 1.0 3.0\n")
        self.refuse(self.vtu, pqr, "bad.pqr:2:")

    def test_missing_boundary_file(self):
        vtu = os.path.join(self.dir, "alone.vtu")
        with open(self.vtu, "rb") as src, open(vtu, "wb") as dst:
            dst.write(src.read())
        self.refuse(vtu, self.pqr, "alone.boundary.vtp: no such file")


def main():
    global SKINMESH
    if len(sys.argv) < 2:
        print("usage: test_pb_solver.py SKINMESH_BINARY [unittest args]", file=sys.stderr)
        return 2
    SKINMESH = sys.argv[1]
    prog = unittest.main(argv=[sys.argv[0]] + sys.argv[2:], exit=False, verbosity=2)
    return 0 if prog.result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
