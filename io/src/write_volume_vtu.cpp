// VTK XML output of a tet mesh through our own checked VTK XML writer (vtk_xml_writer.hpp):
// the tets as an UnstructuredGrid (.vtu) and the boundary triangles as PolyData
// (.boundary.vtp) over the same points, both binary and zlib-compressed, with the array names
// mesh-conventions.md fixes. Second-order meshes use VTK's quadratic cells, whose node order is
// TetMeshData's own; their boundary triangles go into an UnstructuredGrid, since PolyData holds
// linear cells only.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "skinmesh/io/volume_mesh_io.hpp"
#include "vtk_xml_writer.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace detail {

constexpr std::uint8_t kVtkTriangle = 5;            // VTK_TRIANGLE
constexpr std::uint8_t kVtkTetra = 10;              // VTK_TETRA
constexpr std::uint8_t kVtkQuadraticTriangle = 22;  // VTK_QUADRATIC_TRIANGLE
constexpr std::uint8_t kVtkQuadraticTetra = 24;     // VTK_QUADRATIC_TETRA

// Connectivity, offsets and types of the tets, or of the triangles.
std::vector<VtkArray> tet_cells(const TetMeshData& mesh) {
  std::vector<VtkArray> cells = mesh.order == 2 ? vtk_cell_arrays(mesh.tets10) : vtk_cell_arrays(mesh.tets);
  const std::uint8_t type = mesh.order == 2 ? kVtkQuadraticTetra : kVtkTetra;
  cells.push_back(vtk_constant_array("types", mesh.tets.size(), type));
  return cells;
}

std::vector<VtkArray> triangle_cells(const TetMeshData& mesh) {
  std::vector<VtkArray> cells =
      mesh.order == 2 ? vtk_cell_arrays(mesh.triangles6) : vtk_cell_arrays(mesh.triangles);
  const std::uint8_t type = mesh.order == 2 ? kVtkQuadraticTriangle : kVtkTriangle;
  cells.push_back(vtk_constant_array("types", mesh.triangles.size(), type));
  return cells;
}

void put_vtu(std::ostream& out, const TetMeshData& mesh) {
  std::vector<VtkSection> sections;
  sections.push_back({"PointData", "", {}});
  VtkSection cell_data{"CellData", "", {vtk_array("region", mesh.tet_region)}};
  for (const auto& [name, values] : mesh.tet_arrays) cell_data.arrays.push_back(vtk_array(name, values));
  sections.push_back(std::move(cell_data));
  sections.push_back({"Points", "", {vtk_array("Points", mesh.points)}});
  sections.push_back({"Cells", "", tet_cells(mesh)});
  const std::string piece = "NumberOfPoints=\"" + std::to_string(mesh.points.size()) + "\" NumberOfCells=\"" +
                            std::to_string(mesh.tets.size()) + "\"";
  write_vtk_xml(out, "UnstructuredGrid", piece, sections);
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
  const std::string piece = "NumberOfPoints=\"" + std::to_string(mesh.points.size()) + "\" NumberOfCells=\"" +
                            std::to_string(mesh.triangles.size()) + "\"";
  write_vtk_xml(out, "UnstructuredGrid", piece, sections);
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

}  // namespace skinmesh::io
