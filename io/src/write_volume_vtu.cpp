// VTK XML output of a tet mesh through our own checked VTK XML writer (vtk_xml_writer.hpp):
// the tets as an UnstructuredGrid (.vtu) and the boundary triangles as PolyData
// (.boundary.vtp) over the same points, both binary and zlib-compressed, with the array names
// mesh-conventions.md fixes. Second-order meshes use VTK's quadratic cells, whose node order is
// TetMeshData's own; their boundary triangles go into an UnstructuredGrid, since PolyData holds
// linear cells only. The partitioned form (.pvtu, vtk_pieces.hpp) holds one .vtu per piece of tets.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "skinmesh/io/volume_mesh_io.hpp"
#include "vtk_pieces.hpp"
#include "vtk_xml_writer.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace detail {

constexpr std::uint8_t kVtkTriangle = 5;            // VTK_TRIANGLE
constexpr std::uint8_t kVtkTetra = 10;              // VTK_TETRA
constexpr std::uint8_t kVtkQuadraticTriangle = 22;  // VTK_QUADRATIC_TRIANGLE
constexpr std::uint8_t kVtkQuadraticTetra = 24;     // VTK_QUADRATIC_TETRA

// The flat node list of the tets (4 or 10 nodes each, by order), and its width.
const int* tet_nodes(const TetMeshData& mesh) {
  if (mesh.tets.empty()) return nullptr;
  return mesh.order == 2 ? mesh.tets10[0].data() : mesh.tets[0].data();
}

int tet_width(const TetMeshData& mesh) { return mesh.order == 2 ? 10 : 4; }

// Connectivity, offsets and types of the tets (of a piece, renumbered by local), or of the
// triangles.
std::vector<VtkArray> tet_cells(const TetMeshData& mesh, const VtkPiece* piece, const std::vector<int>* local) {
  std::vector<VtkArray> cells = piece                ? piece_cell_arrays(*piece, tet_nodes(mesh), tet_width(mesh), *local)
                                : mesh.order == 2 ? vtk_cell_arrays(mesh.tets10)
                                                  : vtk_cell_arrays(mesh.tets);
  const std::uint8_t type = mesh.order == 2 ? kVtkQuadraticTetra : kVtkTetra;
  cells.push_back(vtk_constant_array("types", piece ? piece->cell_count : mesh.tets.size(), type));
  return cells;
}

std::vector<VtkArray> triangle_cells(const TetMeshData& mesh) {
  std::vector<VtkArray> cells =
      mesh.order == 2 ? vtk_cell_arrays(mesh.triangles6) : vtk_cell_arrays(mesh.triangles);
  const std::uint8_t type = mesh.order == 2 ? kVtkQuadraticTriangle : kVtkTriangle;
  cells.push_back(vtk_constant_array("types", mesh.triangles.size(), type));
  return cells;
}

std::string vtu_piece_attributes(std::size_t points, std::size_t cells) {
  return "NumberOfPoints=\"" + std::to_string(points) + "\" NumberOfCells=\"" + std::to_string(cells) + "\"";
}

// The sections of the whole mesh's .vtu (piece null) or of one piece's, whose points are
// renumbered by local (global index -> local index).
std::vector<VtkSection> vtu_sections(const TetMeshData& mesh, const VtkPiece* piece, const std::vector<int>* local) {
  const int* points_map = piece ? piece->points.data() : nullptr;
  const int* tets = piece ? piece->cells : nullptr;
  const std::size_t points = piece ? piece->points.size() : mesh.points.size();
  const std::size_t cells = piece ? piece->cell_count : mesh.tets.size();
  std::vector<VtkSection> sections;
  sections.push_back({"PointData", "", {}});
  if (piece) sections.back().arrays.push_back(global_id_array(*piece));
  VtkSection cell_data{"CellData", "", {gathered_ints("region", mesh.tet_region.data(), cells, tets)}};
  for (const auto& [name, values] : mesh.tet_arrays) cell_data.arrays.push_back(gathered_tuples(name, values.data(), cells, 1, tets));
  if (piece) cell_data.arrays.push_back(piece_id_array(*piece));
  sections.push_back(std::move(cell_data));
  const double* xyz = mesh.points.empty() ? nullptr : mesh.points[0].data();
  sections.push_back({"Points", "", {gathered_tuples("Points", xyz, points, 3, points_map)}});
  sections.push_back({"Cells", "", tet_cells(mesh, piece, local)});
  return sections;
}

void put_vtu(std::ostream& out, const TetMeshData& mesh) {
  write_vtk_xml(out, "UnstructuredGrid", vtu_piece_attributes(mesh.points.size(), mesh.tets.size()),
                vtu_sections(mesh, nullptr, nullptr));
}

void put_boundary_vtp(std::ostream& out, const TetMeshData& mesh) {
  std::vector<VtkSection> sections;
  sections.push_back({"PointData", "", {}});
  sections.push_back({"CellData", "", {vtk_array("boundary", mesh.triangle_boundary)}});
  sections.push_back({"Points", "", {vtk_array("Points", mesh.points)}});
  sections.push_back({"Polys", "", vtk_cell_arrays(mesh.triangles)});
  const std::string piece = "NumberOfPoints=\"" + std::to_string(mesh.points.size()) +
                            "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" +
                            std::to_string(mesh.triangles.size()) + "\"";
  write_vtk_xml(out, "PolyData", piece, sections);
}

void put_boundary_vtu(std::ostream& out, const TetMeshData& mesh) {
  std::vector<VtkSection> sections;
  sections.push_back({"PointData", "", {}});
  sections.push_back({"CellData", "", {vtk_array("boundary", mesh.triangle_boundary)}});
  sections.push_back({"Points", "", {vtk_array("Points", mesh.points)}});
  sections.push_back({"Cells", "", triangle_cells(mesh)});
  write_vtk_xml(out, "UnstructuredGrid", vtu_piece_attributes(mesh.points.size(), mesh.triangles.size()), sections);
}

// The boundary file's writer for the mesh's order.
void put_boundary(std::ostream& out, const TetMeshData& mesh) {
  if (mesh.order == 2) put_boundary_vtu(out, mesh);
  else put_boundary_vtp(out, mesh);
}

}  // namespace detail

void write_vtu(const std::string& path, const TetMeshData& mesh) {
  check_tet_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { detail::put_vtu(out, mesh); });
}

void write_boundary_vtp(const std::string& path, const TetMeshData& mesh) {
  check_tet_mesh(mesh);
  if (mesh.order != 1) {
    throw std::invalid_argument(path + ": a .vtp (PolyData) cannot hold quadratic triangles; "
                                "write the boundary of a second-order mesh as .vtu");
  }
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { detail::put_boundary_vtp(out, mesh); });
}

void write_boundary_vtu(const std::string& path, const TetMeshData& mesh) {
  check_tet_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { detail::put_boundary_vtu(out, mesh); });
}

void write_vtu_with_boundary(const std::string& path, const std::string& boundary_path, const TetMeshData& mesh) {
  check_tet_mesh(mesh);
  detail::write_streams_atomically(
      {{path, [&mesh](std::ostream& out) { detail::put_vtu(out, mesh); }},
       {boundary_path, [&mesh](std::ostream& out) { detail::put_boundary(out, mesh); }}});
}

void write_partitioned_vtu(const std::string& pvtu_path, const TetMeshData& mesh, const std::vector<int>& piece_of_tet,
                           int pieces) {
  check_tet_mesh(mesh);
  detail::VtkPiecesSpec spec;
  spec.dataset = "UnstructuredGrid";
  spec.points = mesh.points.size();
  spec.cells = mesh.tets.size();
  spec.nodes = detail::tet_nodes(mesh);
  spec.nodes_per_cell = detail::tet_width(mesh);
  spec.piece_attributes = [](const detail::VtkPiece& piece) {
    return detail::vtu_piece_attributes(piece.points.size(), piece.cell_count);
  };
  spec.sections = [&mesh](const detail::VtkPiece& piece, const std::vector<int>& local) {
    return detail::vtu_sections(mesh, &piece, &local);
  };
  detail::write_vtk_pieces(pvtu_path, spec, piece_of_tet, pieces,
                           {{boundary_path_for(pvtu_path, mesh.order),
                             [&mesh](std::ostream& out) { detail::put_boundary(out, mesh); }}});
}

}  // namespace skinmesh::io
