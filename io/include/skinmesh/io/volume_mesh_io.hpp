// Writers for tetrahedral volume meshes with region and boundary markers, in the formats of
// ../shared/docs/mesh-conventions.md: VTK XML UnstructuredGrid (.vtu) with a companion
// NAME.boundary.vtp for the boundary triangles, Gmsh 4.1 (.msh) with physical groups, and
// MEDIT (.mesh) with references. Every file is written under a temporary name in its folder
// and renamed when complete (write_atomically, surface_mesh_io.hpp), so it appears whole or
// not at all.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace skinmesh::io {

// A tet mesh as plain arrays. Region ids: 1 molecule, 2 solvent, 3 cavity; boundary ids:
// 1 molecular surface, 2 outer boundary, 3 cavity surface (mesh-conventions.md).
//
// Second order (order 2): ten-node tets and six-node triangles, stored in VTK's node order:
//   tet10:     vertices 0 1 2 3, then the nodes of edges 01 12 20 03 13 23 (vtkQuadraticTetra);
//   triangle6: vertices 0 1 2, then the nodes of edges 01 12 20 (vtkQuadraticTriangle).
// The formats' own orders, which the writers convert to:
//   VTK (VTK_QUADRATIC_TETRA 24, VTK_QUADRATIC_TRIANGLE 22): as above.
//   Gmsh 4.1 (tet10 type 11, triangle6 type 9): tet edges 01 12 20 03 23 13, i.e. VTK's last
//     two edge nodes swapped (gmsh's node-ordering chart); triangle6 as VTK.
//   MEDIT (TetrahedraP2, TrianglesP2; libMeshb): vertices, then edges 12 23 31 14 24 34 in its
//     1-based names, i.e. VTK's order.
struct TetMeshData {
  std::vector<std::array<double, 3>> points;      // Angstrom
  std::vector<std::array<int, 4>> tets;           // positively oriented (VTK/Gmsh order)
  std::vector<int> tet_region;                    // one per tet
  std::vector<std::array<int, 3>> triangles;      // boundary and interface triangles
  std::vector<int> triangle_boundary;             // one per triangle
  // Optional per-tet Float64 arrays for the .vtu (e.g. "min_dihedral"), each one per tet.
  std::vector<std::pair<std::string, std::vector<double>>> tet_arrays;
  // 1, or 2: then points holds the mid-edge nodes too, and tets10 / triangles6 (parallel to
  // tets / triangles, whose vertices they start with) every element's nodes.
  int order = 1;
  std::vector<std::array<int, 10>> tets10;
  std::vector<std::array<int, 6>> triangles6;
};

// Throws std::invalid_argument naming the first problem (index out of range, arrays of the
// wrong size, a region or boundary id <= 0, an order other than 1 or 2, second-order nodes
// that do not start with the element's vertices).
void check_tet_mesh(const TetMeshData& mesh);

// The companion boundary file of a .vtu path: "out/mesh.vtu" -> "out/mesh.boundary.vtp", or for
// order 2 "out/mesh.boundary.vtu": VTK's PolyData holds linear cells only, so quadratic
// triangles go into an UnstructuredGrid (mesh-conventions.md allows either).
std::string boundary_path_for(const std::string& vtu_path, int order = 1);

// .vtu: binary, zlib-compressed; Float64 points, VTK_TETRA (order 2: VTK_QUADRATIC_TETRA)
// cells, Int32 cell data `region` and the tet arrays as Float64 cell data.
void write_vtu(const std::string& path, const TetMeshData& mesh);
// .vtp over the same points (same order), triangles with Int32 cell data `boundary`. Order 1
// only (std::invalid_argument otherwise).
void write_boundary_vtp(const std::string& path, const TetMeshData& mesh);
// The same as an UnstructuredGrid (.vtu): VTK_TRIANGLE or VTK_QUADRATIC_TRIANGLE cells.
void write_boundary_vtu(const std::string& path, const TetMeshData& mesh);
// Both: path (.vtu) and boundary_path (.vtp for order 1, .vtu for order 2) appear together or
// not at all.
void write_vtu_with_boundary(const std::string& path, const std::string& boundary_path, const TetMeshData& mesh);
// A VTK parallel UnstructuredGrid set (.pvtu) for codes that read a mesh piece by piece: piece k
// as STEM_pieces/STEM_k.vtu next to pvtu_path (piece_path_for, surface_mesh_io.hpp), holding the
// tets t with piece_of_tet[t] == k and only the points (second-order nodes included) they use,
// numbered locally, with the .vtu's cell data (region, the tet arrays) plus point data
// `global_id` (Int64, the point's index in the whole mesh) and cell data `piece`. The boundary
// file is written whole, as for a .vtu (boundary_path_for(pvtu_path)), over all points in their
// global order, so global_id indexes it. All files appear together or not at all. Throws
// std::invalid_argument for a malformed mesh or piece ids (pieces >= 1, one id in [0, pieces)
// per tet), OutputError when a file cannot be written.
void write_partitioned_vtu(const std::string& pvtu_path, const TetMeshData& mesh, const std::vector<int>& piece_of_tet,
                           int pieces);
// Gmsh 4.1 ASCII (tet10 / triangle6 for order 2): one volume entity per region and one surface entity per boundary id,
// each in the physical group of the same id, named in $PhysicalNames (molecule, solvent,
// cavity; molecular_surface, outer_boundary, cavity_surface).
void write_gmsh(const std::string& path, const TetMeshData& mesh);
// MEDIT ASCII (MeshVersionFormatted 2): vertices (reference 0: vertices carry no marker),
// boundary triangles referenced by boundary id, tetrahedra by region id; for order 2 the
// keywords TrianglesP2 and TetrahedraP2 instead of Triangles and Tetrahedra.
void write_medit(const std::string& path, const TetMeshData& mesh);

// The extensions write_volume_mesh understands: ".vtu", ".msh", ".mesh".
const std::vector<std::string>& volume_mesh_extensions();
bool is_volume_mesh_path(const std::string& path);
// True when the path's extension (any case) is .pvtu (write_partitioned_vtu).
bool is_partitioned_volume_path(const std::string& path);

// Writes by extension (case-insensitive); a .vtu also writes its boundary file
// (boundary_path_for; both or neither appear). Returns the
// paths written. Throws std::invalid_argument for an unknown extension or a malformed mesh,
// OutputError when a file cannot be written.
std::vector<std::string> write_volume_mesh(const std::string& path, const TetMeshData& mesh);

}  // namespace skinmesh::io
