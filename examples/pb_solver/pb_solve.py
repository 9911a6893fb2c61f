#!/usr/bin/python3
"""Linearised Poisson-Boltzmann solver (dolfinx 0.5) on SkinMesh's volume meshes.

Reads `skinmesh volume` output as it is, NAME.vtu (tets with cell data `region`: 1 molecule,
2 solvent, 3 cavity) and NAME.boundary.vtp (triangles with cell data `boundary`: 1 molecular
surface, 2 outer boundary, 3 cavity surface), and the point charges of a PQR file. Curved
meshes (`skinmesh volume --order 2`: VTK_QUADRATIC_TETRA cells, boundary in NAME.boundary.vtu
as six-node triangles) are detected from the cell type and solved on a P2 coordinate element,
so that the molecular surface is the mesh's curved one.

Equation, in units where lengths are Angstrom and the potential u is in e / (4 pi eps0 A):
    -div(eps grad u) + eps_out kappa^2 u = 4 pi sum_i q_i delta(x - x_i),
eps = eps_in in region 1, eps_out in region 2 (with ions), cavity_eps in region 3 (no ions).

The point charges are handled by the three-term splitting (Holst, McCammon, Yu, Zhou and Zhu,
Commun. Comput. Phys. 11, 2012): in the molecule u = G + u_h + u_0 with G the Coulomb
potential of the charges in eps_in (analytic) and u_h harmonic in the molecule with
u_h = -G on its surface; in the solvent and cavities u = u_0. Then u_0 is continuous and
regular, and solves the interface problem
    a(u_0, v) = -eps_in * integral over the surface of d(G + u_h)/dn v,
whose surface term is the analytic dG/dn (quadrature on each triangle) plus the discrete flux
of u_h, integral over the molecule of grad u_h . grad v (exact for harmonic u_h).

The reaction potential is phi_reac = u_0(eps problem) - u_0(homogeneous eps_in problem, no
ions), both solved on the same mesh with the same right-hand side (G and u_h cancel), and the
electrostatic solvation energy is 1/2 sum_i q_i phi_reac(x_i). The outer boundary (marker 2)
takes the Debye-Hueckel potential of the charges in eps_out (sum over charges, no ion
exclusion radius; Coulomb for kappa = 0), the homogeneous problem the Coulomb potential in
eps_in.

Exit codes: 0 success, 1 internal error (solver failed), 2 bad input (mesh or PQR), 3 an output
could not be written.
"""
import argparse
import json
import logging
import math
import os
import shutil
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from kirkwood import AVOGADRO, COULOMB_KJ_MOL_A, ELEMENTARY_CHARGE, VACUUM_PERMITTIVITY  # noqa: E402

BOLTZMANN = 1.380649e-23
# FFCx waits 10 s by default for another process compiling the same form; parallel runs on a
# loaded machine take longer than that.
JIT = {"timeout": 600}


class InputError(Exception):
    """Bad input: reported as one line naming the file, exit code 2."""


class OutputError(Exception):
    """An output could not be written: exit code 3."""


# --------------------------------------------------------------------------------------------
# Input

def read_pqr(path):
    """Charges (e), positions (A) and source line numbers of the ATOM/HETATM records of a PQR.

    The record is whitespace separated and ends in `x y z charge radius`, so the last five
    fields are taken whatever the name fields hold (CRLF line ends are fine).
    """
    charges, positions, lines = [], [], []
    try:
        with open(path, "r", encoding="utf-8", errors="replace") as f:
            for lineno, line in enumerate(f, 1):
                fields = line.split()
                if not fields or fields[0] not in ("ATOM", "HETATM"):
                    continue
                if len(fields) < 6:
                    raise InputError(f"{path}:{lineno}: ATOM record with fewer than 6 fields")
                try:
                    x, y, z, q, r = (float(v) for v in fields[-5:])
                except ValueError:
                    raise InputError(f"{path}:{lineno}: expected 'x y z charge radius' at the end of the record")
                if not all(math.isfinite(v) for v in (x, y, z, q, r)):
                    raise InputError(f"{path}:{lineno}: non-finite number")
                if q != 0.0:
                    charges.append(q)
                    positions.append((x, y, z))
                    lines.append(lineno)
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror}")
    if not charges:
        raise InputError(f"{path}: no charged ATOM/HETATM records")
    return np.array(charges), np.array(positions, dtype=float).reshape(-1, 3), lines


def _vtk_int_array(data, name, path, what):
    import vtk.util.numpy_support as ns
    arr = data.GetCellData().GetArray(name)
    if arr is None:
        raise InputError(f"{path}: no cell data array '{name}' ({what}); not a SkinMesh volume mesh")
    if arr.GetNumberOfComponents() != 1:
        raise InputError(f"{path}: cell data '{name}' has {arr.GetNumberOfComponents()} components, expected 1")
    return ns.vtk_to_numpy(arr).astype(np.int64)


def _read_grid(path):
    """The VTK UnstructuredGrid in the .vtu at path; InputError when it is missing, unreadable or empty."""
    import vtk

    if not os.path.isfile(path):
        raise InputError(f"{path}: no such file")
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    if reader.GetErrorCode() != 0 or grid is None or grid.GetNumberOfCells() == 0:
        raise InputError(f"{path}: not a readable VTK UnstructuredGrid with cells")
    return grid


def read_volume(vtu_path):
    """Points, tets (VTK node order), regions and geometric order (1 or 2) of the .vtu.

    Linear tets (VTK_TETRA) or ten-node tets (VTK_QUADRATIC_TETRA, `skinmesh volume --order 2`),
    one kind for the whole mesh.
    """
    import vtk
    import vtk.util.numpy_support as ns

    grid = _read_grid(vtu_path)
    points = ns.vtk_to_numpy(grid.GetPoints().GetData()).astype(np.float64)
    types = ns.vtk_to_numpy(grid.GetCellTypesArray())
    order = 2 if types[0] == vtk.VTK_QUADRATIC_TETRA else 1
    kind = vtk.VTK_QUADRATIC_TETRA if order == 2 else vtk.VTK_TETRA
    if np.any(types != kind):
        raise InputError(f"{vtu_path}: {int(np.sum(types != kind))} cells are not "
                         f"{'ten-node' if order == 2 else 'linear'} tetrahedra like the first")
    nodes = 10 if order == 2 else 4
    conn = ns.vtk_to_numpy(grid.GetCells().GetConnectivityArray()).astype(np.int64).reshape(-1, nodes)
    region = _vtk_int_array(grid, "region", vtu_path, "1 molecule, 2 solvent, 3 cavity")
    return points, conn, region, order


def read_boundary(vtp_path, order, points, vtu_path):
    """Triangles (3 or 6 nodes, VTK order) and markers of the boundary file.

    Linear meshes: NAME.boundary.vtp (PolyData). Second-order meshes: NAME.boundary.vtu, an
    UnstructuredGrid of VTK_QUADRATIC_TRIANGLE (PolyData holds linear cells only).
    """
    import vtk
    import vtk.util.numpy_support as ns

    if not os.path.isfile(vtp_path):
        raise InputError(f"{vtp_path}: no such file")
    if order == 1:
        preader = vtk.vtkXMLPolyDataReader()
        preader.SetFileName(vtp_path)
        preader.Update()
        poly = preader.GetOutput()
        if preader.GetErrorCode() != 0 or poly is None or poly.GetNumberOfCells() == 0:
            raise InputError(f"{vtp_path}: not a readable VTK PolyData with cells")
        if poly.GetNumberOfVerts() or poly.GetNumberOfLines() or poly.GetNumberOfStrips():
            raise InputError(f"{vtp_path}: holds cells other than triangles")
        polys = poly.GetPolys()
        if polys.GetNumberOfCells() * 3 != polys.GetNumberOfConnectivityIds():
            raise InputError(f"{vtp_path}: polygons other than triangles")
        tris = ns.vtk_to_numpy(polys.GetConnectivityArray()).astype(np.int64).reshape(-1, 3)
    else:
        poly = _read_grid(vtp_path)
        types = ns.vtk_to_numpy(poly.GetCellTypesArray())
        if np.any(types != vtk.VTK_QUADRATIC_TRIANGLE):
            raise InputError(f"{vtp_path}: {int(np.sum(types != vtk.VTK_QUADRATIC_TRIANGLE))} cells are not "
                             f"six-node triangles (the tets of {vtu_path} are ten-node)")
        tris = ns.vtk_to_numpy(poly.GetCells().GetConnectivityArray()).astype(np.int64).reshape(-1, 6)
    marker = _vtk_int_array(poly, "boundary", vtp_path, "1 molecular surface, 2 outer boundary, 3 cavity surface")
    bpoints = ns.vtk_to_numpy(poly.GetPoints().GetData()).astype(np.float64)
    # The convention shares the point set, so the triangles index the tet mesh's points.
    if bpoints.shape != points.shape or not np.array_equal(bpoints, points):
        raise InputError(f"{vtp_path}: its points differ from those of {vtu_path} (the conventions share one point set)")
    return tris, marker


def default_boundary_path(vtu_path, order):
    """NAME.boundary.vtp beside NAME.vtu, or NAME.boundary.vtu for a second-order mesh."""
    stem = vtu_path[:-4] if vtu_path.endswith(".vtu") else vtu_path
    return stem + (".boundary.vtu" if order == 2 else ".boundary.vtp")


# --------------------------------------------------------------------------------------------
# Mesh checks (every one that fails is a refusal, never a warning)

def check_markers(vtu_path, vtp_path, region, tris, marker):
    bad = np.setdiff1d(np.unique(region), [1, 2, 3])
    if bad.size:
        raise InputError(f"{vtu_path}: region ids {bad.tolist()} outside 1 molecule, 2 solvent, 3 cavity")
    for rid, name in ((1, "molecule"), (2, "solvent")):
        if not np.any(region == rid):
            raise InputError(f"{vtu_path}: no tets of region {rid} ({name})")
    bad = np.setdiff1d(np.unique(marker), [1, 2, 3])
    if bad.size:
        raise InputError(f"{vtp_path}: boundary ids {bad.tolist()} outside 1, 2, 3")
    if not np.any(marker == 1):
        raise InputError(f"{vtp_path}: no molecular-surface triangles (boundary 1)")
    if not np.any(marker == 2):
        raise InputError(f"{vtp_path}: no outer-boundary triangles (boundary 2): the mesh has no solvent boundary")
    # The molecular surface (1 and 3) must be closed: every edge in an even number of triangles.
    surf = np.sort(tris[(marker == 1) | (marker == 3)][:, :3], axis=1)
    edges = np.concatenate([surf[:, [0, 1]], surf[:, [1, 2]], surf[:, [0, 2]]])
    _, counts = np.unique(edges, axis=0, return_counts=True)
    odd = int(np.sum(counts % 2 == 1))
    if odd:
        raise InputError(f"{vtp_path}: open molecular surface: {odd} edges of the boundary 1/3 triangles "
                         f"lie in an odd number of them")


def build_mesh(points, conn, order):
    """The dolfinx mesh with a P1 or (ten-node tets) P2 coordinate element.

    Also returns, for each input point that is a tet vertex, its topology vertex (-1 for the
    mid-edge nodes), and the input index of each cell.
    """
    import ufl
    from mpi4py import MPI
    import dolfinx.cpp.io
    import dolfinx.mesh

    domain = ufl.Mesh(ufl.VectorElement("Lagrange", ufl.tetrahedron, order))
    if order == 2:
        # VTK's ten-node order to dolfinx's (basix's edge numbering).
        conn = conn[:, dolfinx.cpp.io.perm_vtk(dolfinx.mesh.CellType.tetrahedron, 10)]
    msh = dolfinx.mesh.create_mesh(MPI.COMM_SELF, conn, points, domain)
    tdim = 3
    msh.topology.create_connectivity(tdim, 0)
    msh.topology.create_connectivity(tdim - 1, 0)
    msh.topology.create_connectivity(tdim - 1, tdim)
    msh.topology.create_connectivity(tdim, tdim - 1)
    # Input point index -> topology vertex, through the geometry nodes of each cell (its first
    # four are the vertices, in the topology's order).
    nc = msh.topology.index_map(tdim).size_local
    c2v = msh.topology.connectivity(tdim, 0).array.reshape(nc, 4)
    c2g = msh.geometry.dofmap.array.reshape(nc, -1)[:, :4]
    node_input = np.asarray(msh.geometry.input_global_indices, dtype=np.int64)
    input_to_vertex = np.full(points.shape[0], -1, dtype=np.int64)
    input_to_vertex[node_input[c2g.ravel()]] = c2v.ravel()
    cell_input = np.asarray(msh.topology.original_cell_index, dtype=np.int64)
    return msh, input_to_vertex, cell_input


def classify_facets(vtu_path, vtp_path, msh, input_to_vertex, cell_region, tris, marker):
    """Facet indices of the molecular surface (with their region-1 cell) and of the outer boundary.

    The markers must agree with the regions: boundary 1 is every facet between region 1 and 2,
    3 every facet between 1 and 3, 2 every facet on the mesh's exterior (and none of region 1).
    """
    nf = msh.topology.index_map(2).size_local
    f2v = np.sort(msh.topology.connectivity(2, 0).array.reshape(nf, 3), axis=1).astype(np.int64)
    nv = np.int64(msh.topology.index_map(0).size_local)
    keys = (f2v[:, 0] * nv + f2v[:, 1]) * nv + f2v[:, 2]
    order = np.argsort(keys)
    tv = input_to_vertex[tris[:, :3]]
    if np.any(tv < 0):
        raise InputError(f"{vtp_path}: triangles use points that no tet of {vtu_path} uses")
    tv = np.sort(tv, axis=1)
    tkeys = (tv[:, 0] * nv + tv[:, 1]) * nv + tv[:, 2]
    pos = np.searchsorted(keys[order], tkeys)
    pos = np.minimum(pos, nf - 1)
    found = keys[order][pos] == tkeys
    if not np.all(found):
        raise InputError(f"{vtp_path}: {int(np.sum(~found))} boundary triangles are not faces of the tets "
                         f"of {vtu_path} (first: triangle {int(np.argmin(found))})")
    tfacet = order[pos]
    if np.unique(tfacet).size != tfacet.size:
        raise InputError(f"{vtp_path}: a triangle is listed twice")

    f2c = msh.topology.connectivity(2, 3)
    offs = f2c.offsets
    ncell = np.diff(offs)
    first = f2c.array[offs[:-1]]
    second = np.where(ncell == 2, f2c.array[np.minimum(offs[:-1] + 1, len(f2c.array) - 1)], -1)
    r1 = cell_region[first]
    r2 = np.where(ncell == 2, cell_region[np.maximum(second, 0)], 0)
    lo, hi = np.minimum(r1, r2), np.maximum(r1, r2)
    facet_marker = np.zeros(nf, dtype=np.int64)
    facet_marker[tfacet] = marker
    expected = np.zeros(nf, dtype=np.int64)
    expected[(ncell == 2) & (lo == 1) & (hi == 2)] = 1
    expected[(ncell == 2) & (lo == 1) & (hi == 3)] = 3
    expected[ncell == 1] = 2
    if np.any((ncell == 1) & (r1 == 1)):
        raise InputError(f"{vtu_path}: the molecule (region 1) reaches the outer boundary of the mesh")
    names = {0: "no marker", 1: "boundary 1", 2: "boundary 2", 3: "boundary 3"}
    wrong = facet_marker != expected
    if np.any(wrong):
        i = int(np.argmax(wrong))
        raise InputError(f"{vtp_path}: markers disagree with the regions of {vtu_path} on {int(np.sum(wrong))} "
                         f"facets (e.g. a facet between regions {int(lo[i])} and {int(hi[i])} carries "
                         f"{names[int(facet_marker[i])]}, expected {names[int(expected[i])]})")
    surface = np.flatnonzero((expected == 1) | (expected == 3))
    surface_cell = np.where(r1[surface] == 1, first[surface], second[surface])
    outer = np.flatnonzero(expected == 2)
    return surface.astype(np.int32), surface_cell.astype(np.int32), outer.astype(np.int32)


# --------------------------------------------------------------------------------------------
# Analytic parts

def coulomb(x, q, xq, eps, kappa=0.0, chunk=2_000_000):
    """sum_i q_i exp(-kappa r_i) / (eps r_i) at the points x (n, 3)."""
    out = np.zeros(x.shape[0])
    step = max(1, chunk // max(1, len(q)))
    for s in range(0, x.shape[0], step):
        d = np.linalg.norm(x[s:s + step, None, :] - xq[None, :, :], axis=2)
        out[s:s + step] = np.sum(q * np.exp(-kappa * d) / d, axis=1) / eps
    return out


def coulomb_flux(x, n, q, xq, chunk=2_000_000):
    """-eps dG/dn = sum_i q_i (x - x_i).n / |x - x_i|^3 at the points x with normals n."""
    out = np.zeros(x.shape[0])
    step = max(1, chunk // max(1, len(q)))
    for s in range(0, x.shape[0], step):
        d = x[s:s + step, None, :] - xq[None, :, :]
        r = np.linalg.norm(d, axis=2)
        out[s:s + step] = np.sum(q * np.einsum("pcj,pj->pc", d, n[s:s + step]) / r**3, axis=1)
    return out


def debye_kappa(ionic_strength, eps_out, temperature):
    """Inverse Debye length (1/A) of a 1:1 electrolyte of ionic strength I (mol/L)."""
    if ionic_strength <= 0:
        return 0.0
    k2 = 2.0 * ionic_strength * 1000.0 * AVOGADRO * ELEMENTARY_CHARGE**2 / (
        VACUUM_PERMITTIVITY * eps_out * BOLTZMANN * temperature)
    return math.sqrt(k2) * 1e-10


# --------------------------------------------------------------------------------------------
# Finite elements

def surface_source(V, msh, surface, surface_cell, q, xq, qdeg):
    """b_i = integral over the molecular surface of (-eps_in dG/dn) phi_i, n out of the molecule.

    Assembled by hand, face by face, because G over thousands of charges is no UFL expression
    one wants to compile. Each face is integrated on the reference facet of its molecule cell:
    a triangle rule mapped onto that facet, pushed through the cell's coordinate map (affine for
    P1 geometry, quadratic for curved P2 cells, so the curved surface's points, normals and area
    elements are the exact ones of the mesh), and the cell's basis functions tabulated there.
    """
    import basix

    deg = V.ufl_element().degree()
    if deg not in (1, 2):
        raise ValueError("degree 1 or 2 only")
    x = msh.geometry.x
    nc = msh.topology.index_map(3).size_local
    c2g = msh.geometry.dofmap.array.reshape(nc, -1)
    gdeg = 2 if c2g.shape[1] == 10 else 1
    c2f = msh.topology.connectivity(3, 2).array.reshape(nc, 4)
    local_facet = np.argmax(c2f[surface_cell] == surface[:, None], axis=1)

    # Lagrange elements of degree <= 2 have the same nodes in every basix variant: vertices and
    # edge midpoints, in the order of the dofmaps.
    geometry_element = basix.create_element(basix.ElementFamily.P, basix.CellType.tetrahedron, gdeg,
                                            basix.LagrangeVariant.equispaced)
    space_element = basix.create_element(basix.ElementFamily.P, basix.CellType.tetrahedron, deg,
                                         basix.LagrangeVariant.equispaced)
    ref_vertices = basix.geometry(basix.CellType.tetrahedron)
    ref_facets = basix.topology(basix.CellType.tetrahedron)[2]
    ref_normals = basix.cell.facet_outward_normals(basix.CellType.tetrahedron)
    pts, wts = basix.make_quadrature(basix.CellType.triangle, qdeg)
    dofs_all = np.array([V.dofmap.cell_dofs(c) for c in surface_cell], dtype=np.int64)
    b = np.zeros(V.dofmap.index_map.size_local + V.dofmap.index_map.num_ghosts)
    for lf in range(4):
        sel = np.flatnonzero(local_facet == lf)
        if sel.size == 0:
            continue
        v0, v1, v2 = (ref_vertices[i] for i in ref_facets[lf])
        t1, t2 = v1 - v0, v2 - v0
        X = v0 + pts[:, :1] * t1 + pts[:, 1:2] * t2  # (p, 3) on the reference facet
        tab = geometry_element.tabulate(1, X)[:, :, :, 0]  # (4, p, nodes)
        xg = x[c2g[surface_cell[sel]]]  # (m, nodes, 3)
        xp = np.einsum("pn,mni->mpi", tab[0], xg)
        J = np.einsum("kpn,mni->mpik", tab[1:], xg)  # (m, p, 3, 3): d x_i / d X_k
        T1, T2 = J @ t1, J @ t2
        cr = np.cross(T1, T2)
        area = np.linalg.norm(cr, axis=2)  # area element over the reference triangle
        normal = cr / area[..., None]
        # Out of the molecule cell: the side of the reference facet's outward normal.
        outward = np.linalg.solve(np.swapaxes(J, 2, 3), np.broadcast_to(ref_normals[lf], J.shape[:3]))
        normal *= np.sign(np.einsum("mpi,mpi->mp", normal, outward))[..., None]
        m, p = xp.shape[0], xp.shape[1]
        flux = coulomb_flux(xp.reshape(-1, 3), normal.reshape(-1, 3), q, xq).reshape(m, p)
        weighted = flux * wts[None, :] * area
        phi = space_element.tabulate(0, X)[0, :, :, 0]  # (p, cell dofs)
        np.add.at(b, dofs_all[sel], weighted @ phi)
    return b[:V.dofmap.index_map.size_local]


def solve_spd(A, b, V, solver, rtol):
    from petsc4py import PETSc
    import dolfinx.fem

    ksp = PETSc.KSP().create(A.getComm())
    ksp.setOperators(A)
    if solver == "direct":
        ksp.setType("preonly")
        ksp.getPC().setType("lu")
        ksp.getPC().setFactorSolverType("mumps")
    else:
        ksp.setType("cg")
        ksp.getPC().setType("hypre")
        ksp.getPC().setHYPREType("boomeramg")
        ksp.setTolerances(rtol=rtol, atol=0.0, max_it=2000)
    u = dolfinx.fem.Function(V)
    ksp.solve(b, u.vector)
    reason = ksp.getConvergedReason()
    if reason <= 0:
        raise RuntimeError(f"linear solver did not converge (PETSc reason {reason}, "
                           f"{ksp.getIterationNumber()} iterations)")
    u.x.scatter_forward()
    its = ksp.getIterationNumber()
    ksp.destroy()
    return u, its


def assemble_and_solve(a_form, bcs, rhs_array, V, solver, rtol):
    import dolfinx.fem
    import dolfinx.fem.petsc
    import dolfinx.la
    from petsc4py import PETSc

    A = dolfinx.fem.petsc.assemble_matrix(a_form, bcs=bcs)
    A.assemble()
    b = dolfinx.la.create_petsc_vector(V.dofmap.index_map, V.dofmap.index_map_bs)
    b.array[:] = rhs_array
    dolfinx.fem.petsc.apply_lifting(b, [a_form], [bcs])
    b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    dolfinx.fem.petsc.set_bc(b, bcs)
    u, its = solve_spd(A, b, V, solver, rtol)
    A.destroy()
    b.destroy()
    return u, its


def write_potential(path, msh, cell_tags, phi):
    """XDMF (+ its .h5) of the P1 potential, written in a temporary folder and moved in place."""
    from mpi4py import MPI
    import dolfinx.io

    path = os.path.abspath(path)
    folder, name = os.path.split(path)
    if not name.endswith(".xdmf"):
        raise OutputError(f"{path}: the potential is written as XDMF; name it .xdmf")
    stem = name[:-5]
    try:
        tmp = tempfile.mkdtemp(prefix=".pb_solve.", dir=folder or ".")
    except OSError as e:
        raise OutputError(f"{path}: cannot write: {e.strerror}")
    try:
        with dolfinx.io.XDMFFile(MPI.COMM_SELF, os.path.join(tmp, name), "w") as xf:
            xf.write_mesh(msh)
            xf.write_meshtags(cell_tags)
            xf.write_function(phi)
        # The .xdmf names its .h5 by a relative path, so both keep their names; the .xdmf last.
        os.replace(os.path.join(tmp, stem + ".h5"), os.path.join(folder, stem + ".h5"))
        os.replace(os.path.join(tmp, name), path)
    except (OSError, RuntimeError) as e:
        raise OutputError(f"{path}: cannot write: {e}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


# --------------------------------------------------------------------------------------------

def run(args):
    import ufl
    import dolfinx.fem
    import dolfinx.fem.petsc
    import dolfinx.geometry
    import dolfinx.mesh
    from petsc4py import PETSc

    logging.getLogger().setLevel(logging.WARNING)  # FFCx logs every JIT compilation at INFO
    t0 = time.perf_counter()
    vtu = args.mesh
    if args.eps_in <= 0 or args.eps_out <= 0 or (args.cavity_eps is not None and args.cavity_eps <= 0):
        raise InputError("dielectric constants must be positive")
    if args.ionic_strength < 0:
        raise InputError("--ionic-strength must be >= 0")
    cavity_eps = args.eps_out if args.cavity_eps is None else args.cavity_eps
    q, xq, qlines = read_pqr(args.pqr)
    points, conn, region_in, order = read_volume(vtu)
    vtp = args.boundary or default_boundary_path(vtu, order)
    tris, marker = read_boundary(vtp, order, points, vtu)
    check_markers(vtu, vtp, region_in, tris, marker)
    msh, input_to_vertex, cell_input = build_mesh(points, conn, order)
    cell_region = region_in[cell_input]
    surface, surface_cell, outer = classify_facets(vtu, vtp, msh, input_to_vertex, cell_region, tris, marker)

    # Every charge inside a molecule tet (all tets that contain it, for a charge on a face).
    tree = dolfinx.geometry.BoundingBoxTree(msh, 3)
    cand = dolfinx.geometry.compute_collisions(tree, xq)
    coll = dolfinx.geometry.compute_colliding_cells(msh, cand, xq)
    charge_cell = np.empty(len(q), dtype=np.int32)
    for i in range(len(q)):
        cells = coll.links(i)
        if len(cells) == 0:
            raise InputError(f"{args.pqr}:{qlines[i]}: charge at ({xq[i][0]:g}, {xq[i][1]:g}, {xq[i][2]:g}) "
                             f"lies outside the mesh")
        regs = np.unique(cell_region[cells])
        if not np.array_equal(regs, [1]):
            where = "on the molecular surface" if 1 in regs else f"in region {int(regs[0])}"
            raise InputError(f"{args.pqr}:{qlines[i]}: charge at ({xq[i][0]:g}, {xq[i][1]:g}, {xq[i][2]:g}) "
                             f"lies {where}, not inside the molecule (region 1)")
        charge_cell[i] = cells[0]
    t_read = time.perf_counter() - t0

    kappa = debye_kappa(args.ionic_strength, args.eps_out, args.temperature)
    V = dolfinx.fem.FunctionSpace(msh, ("Lagrange", args.degree), jit_params=JIT)
    ndofs = V.dofmap.index_map.size_local
    ncells = msh.topology.index_map(3).size_local
    cell_tags = dolfinx.mesh.meshtags(msh, 3, np.arange(ncells, dtype=np.int32), cell_region.astype(np.int32))
    cell_tags.name = "region"
    dx = ufl.Measure("dx", domain=msh, subdomain_data=cell_tags)
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
    dof_x = V.tabulate_dof_coordinates()
    surface_dofs = dolfinx.fem.locate_dofs_topological(V, 2, surface)
    outer_dofs = dolfinx.fem.locate_dofs_topological(V, 2, outer)
    molecule_cells = np.flatnonzero(cell_region == 1).astype(np.int32)
    molecule_dofs = dolfinx.fem.locate_dofs_topological(V, 3, molecule_cells)

    # u_h: harmonic in the molecule, -G on its surface; zero (unused) elsewhere.
    t1 = time.perf_counter()
    g_h = dolfinx.fem.Function(V)
    g_h.x.array[surface_dofs] = -coulomb(dof_x[surface_dofs], q, xq, args.eps_in)
    fixed = np.union1d(surface_dofs, np.setdiff1d(np.arange(ndofs, dtype=np.int32), molecule_dofs)).astype(np.int32)
    bc_h = dolfinx.fem.dirichletbc(g_h, fixed)
    # The zero mass term over every cell puts the fixed dofs outside the molecule into the
    # sparsity pattern, so that their rows get the unit diagonal of the Dirichlet condition.
    zero = dolfinx.fem.Constant(msh, 0.0)
    a_h = dolfinx.fem.form(ufl.inner(ufl.grad(u), ufl.grad(v)) * dx(1) + zero * u * v * dx, jit_params=JIT)
    u_h, its_h = assemble_and_solve(a_h, [bc_h], np.zeros(len(g_h.x.array)), V, args.solver, args.rtol)

    # Right-hand side of u_0: -eps_in (analytic dG/dn + discrete flux of u_h) on the surface.
    flux_h = dolfinx.fem.petsc.assemble_vector(
        dolfinx.fem.form(ufl.inner(ufl.grad(u_h), ufl.grad(v)) * dx(1), jit_params=JIT))
    flux_h.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    rhs = surface_source(V, msh, surface, surface_cell, q, xq, args.quadrature_degree)
    rhs -= args.eps_in * flux_h.array[:len(rhs)]
    flux_h.destroy()
    t_source = time.perf_counter() - t1

    def solve_u0(eps_by_region, kap, eps_bc):
        eps = dolfinx.fem.Function(dolfinx.fem.FunctionSpace(msh, ("DG", 0), jit_params=JIT))
        eps.x.array[:] = np.vectorize(eps_by_region.get)(cell_region)
        form = ufl.inner(eps * ufl.grad(u), ufl.grad(v)) * dx
        if kap > 0:
            form += dolfinx.fem.Constant(msh, float(eps_bc * kap * kap)) * u * v * dx(2)
        g = dolfinx.fem.Function(V)
        g.x.array[outer_dofs] = coulomb(dof_x[outer_dofs], q, xq, eps_bc, kap)
        bc = dolfinx.fem.dirichletbc(g, outer_dofs)
        return assemble_and_solve(dolfinx.fem.form(form, jit_params=JIT), [bc], rhs, V, args.solver, args.rtol)

    t2 = time.perf_counter()
    u_sol, its_sol = solve_u0({1: args.eps_in, 2: args.eps_out, 3: cavity_eps}, kappa, args.eps_out)
    u_ref, its_ref = solve_u0({1: args.eps_in, 2: args.eps_in, 3: args.eps_in}, 0.0, args.eps_in)
    t_solve = time.perf_counter() - t2

    # Reference "mesh": the homogeneous problem solved on the same mesh, phi_reac = u_0 - u_0,ref.
    # Reference "analytic": its potential is G exactly, so phi_reac = u_h + u_0 at the charges;
    # u_0,ref carries the steep exterior Coulomb field at eps_in, whose discretisation error
    # (P1 above all) the analytic reference does not add.
    phi_reac_mesh = (u_sol.eval(xq, charge_cell) - u_ref.eval(xq, charge_cell)).ravel()
    energy_mesh = 0.5 * float(np.sum(q * phi_reac_mesh)) * COULOMB_KJ_MOL_A
    phi_reac_an = (u_sol.eval(xq, charge_cell) + u_h.eval(xq, charge_cell)).ravel()
    energy_an = 0.5 * float(np.sum(q * phi_reac_an)) * COULOMB_KJ_MOL_A
    energy = energy_an if args.reference == "analytic" else energy_mesh
    # Region volumes of the mesh as the solver integrates it (curved cells included).
    region_volume = {str(r): float(dolfinx.fem.assemble_scalar(dolfinx.fem.form(
        dolfinx.fem.Constant(msh, 1.0) * dx(r), jit_params=JIT))) for r in (1, 2, 3)}

    result = {
        "mesh": os.path.abspath(vtu), "pqr": os.path.abspath(args.pqr), "degree": args.degree,
        "geometry_order": order, "region_volume_A3": region_volume,
        "eps_in": args.eps_in, "eps_out": args.eps_out, "cavity_eps": cavity_eps,
        "ionic_strength": args.ionic_strength, "kappa_per_A": kappa, "temperature": args.temperature,
        "charges": int(len(q)), "total_charge": float(np.sum(q)),
        "tets": int(ncells), "tets_by_region": {str(r): int(np.sum(cell_region == r)) for r in (1, 2, 3)},
        "surface_triangles": int(len(surface)), "outer_triangles": int(len(outer)), "dofs": int(ndofs),
        "iterations": {"u_h": its_h, "solvated": its_sol, "reference": its_ref},
        "reference": args.reference, "energy_kj_mol": energy,
        "energy_analytic_reference_kj_mol": energy_an, "energy_mesh_reference_kj_mol": energy_mesh,
        "seconds": {"read_and_check": t_read, "u_h_and_source": t_source, "solves": t_solve},
    }

    if args.output:
        # Total potential in kT/e: u_0 everywhere plus G + u_h in the molecule (zero on its surface).
        V1 = dolfinx.fem.FunctionSpace(msh, ("Lagrange", 1), jit_params=JIT)
        phi = dolfinx.fem.Function(V1)
        phi.name = "phi"
        phi.interpolate(u_sol)
        uh1 = dolfinx.fem.Function(V1)
        uh1.interpolate(u_h)
        mol1 = dolfinx.fem.locate_dofs_topological(V1, 3, molecule_cells)
        surf1 = dolfinx.fem.locate_dofs_topological(V1, 2, surface)
        inner1 = np.setdiff1d(mol1, surf1)
        x1 = V1.tabulate_dof_coordinates()[inner1]
        with np.errstate(divide="ignore"):
            gv = coulomb(x1, q, xq, args.eps_in)
        gv[~np.isfinite(gv)] = 0.0  # a vertex on a charge: leave the regular part there
        phi.x.array[inner1] += gv + uh1.x.array[inner1]
        kt_over_e = BOLTZMANN * args.temperature / ELEMENTARY_CHARGE
        unit_volts = ELEMENTARY_CHARGE / (4.0 * math.pi * VACUUM_PERMITTIVITY * 1e-10)
        phi.x.array[:] *= unit_volts / kt_over_e
        write_potential(args.output, msh, cell_tags, phi)
        result["output"] = os.path.abspath(args.output)

    result["seconds"]["total"] = time.perf_counter() - t0
    return result


def main(argv=None):
    ap = argparse.ArgumentParser(
        description="Linearised Poisson-Boltzmann electrostatic solvation energy on a SkinMesh volume mesh "
                    "(NAME.vtu + NAME.boundary.vtp from `skinmesh volume`).")
    ap.add_argument("mesh", help="NAME.vtu from `skinmesh volume` (NAME.boundary.vtp is read beside it)")
    ap.add_argument("pqr", help="PQR file with the point charges (x y z charge radius)")
    ap.add_argument("--boundary", help="boundary triangles, default NAME.boundary.vtp (NAME.boundary.vtu for "
                                       "a curved mesh)")
    ap.add_argument("--eps-in", type=float, default=1.0, help="dielectric constant of the molecule, region 1 (1)")
    ap.add_argument("--eps-out", type=float, default=78.54, help="dielectric constant of the solvent, region 2 (78.54)")
    ap.add_argument("--cavity-eps", type=float, default=None, help="dielectric constant of cavities, region 3 (eps-out)")
    ap.add_argument("--ionic-strength", type=float, default=0.0,
                    help="1:1 salt, mol/L, in region 2 (0 = Poisson; gives the Debye kappa)")
    ap.add_argument("--temperature", type=float, default=298.15, help="K, for kappa and the kT/e unit (298.15)")
    ap.add_argument("--degree", type=int, choices=(1, 2), default=2, help="Lagrange degree, P1 or P2 (2)")
    ap.add_argument("--quadrature-degree", type=int, default=8,
                    help="degree of the triangle rule for the surface source dG/dn (8)")
    ap.add_argument("--solver", choices=("cg", "direct"), default="cg",
                    help="CG with BoomerAMG, or MUMPS LU (cg)")
    ap.add_argument("--rtol", type=float, default=1e-10, help="relative residual of CG (1e-10)")
    ap.add_argument("--reference", choices=("analytic", "mesh"), default="analytic",
                    help="homogeneous eps_in problem: its exact potential G, or solved on the same mesh (analytic)")
    ap.add_argument("-o", "--output", help="write the potential (kT/e, P1) as XDMF to this .xdmf")
    ap.add_argument("--json", help="also write the result as JSON to this file")
    args = ap.parse_args(argv)
    try:
        result = run(args)
    except InputError as e:
        print(f"pb_solve: error: {e}", file=sys.stderr)
        return 2
    except OutputError as e:
        print(f"pb_solve: error: {e}", file=sys.stderr)
        return 3
    except RuntimeError as e:
        print(f"pb_solve: error: {e}", file=sys.stderr)
        return 1
    if args.json:
        try:
            tmp = args.json + ".tmp"
            with open(tmp, "w") as f:
                json.dump(result, f, indent=1)
            os.replace(tmp, args.json)
        except OSError as e:
            print(f"pb_solve: error: {args.json}: cannot write: {e.strerror}", file=sys.stderr)
            return 3
    r = result
    print(f"mesh          {r['mesh']}: {r['tets']} {'curved ten-node ' if r['geometry_order'] == 2 else ''}tets (molecule {r['tets_by_region']['1']}, solvent "
          f"{r['tets_by_region']['2']}, cavity {r['tets_by_region']['3']}), {r['surface_triangles']} surface "
          f"+ {r['outer_triangles']} outer triangles")
    print(f"problem       P{r['degree']}, {r['dofs']} dofs; {r['charges']} charges (total {r['total_charge']:+.4f} e); "
          f"eps {r['eps_in']:g} / {r['eps_out']:g} (cavity {r['cavity_eps']:g}); kappa {r['kappa_per_A']:.5f} 1/A")
    print(f"solver        CG iterations u_h {r['iterations']['u_h']}, solvated {r['iterations']['solvated']}, "
          f"reference {r['iterations']['reference']}; {r['seconds']['total']:.2f} s in all")
    print(f"energy        {r['energy_kj_mol']:.3f} kJ/mol  (reference problem analytic "
          f"{r['energy_analytic_reference_kj_mol']:.3f}, on the mesh {r['energy_mesh_reference_kj_mol']:.3f})")
    if args.output:
        print(f"wrote         {r['output']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
