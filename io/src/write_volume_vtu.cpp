// VTK XML output of a tet mesh through our own checked VTK XML writer (vtk_xml_writer.hpp):
// the tets as an UnstructuredGrid (.vtu) and the boundary triangles as PolyData
// (.boundary.vtp) over the same points, both binary and zlib-compressed, with the array names
// mesh-conventions.md fixes.
#include <cstdint>
#include <string>
#include <vector>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "skinmesh/io/volume_mesh_io.hpp"
#include "vtk_xml_writer.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace detail {

constexpr std::uint8_t kVtkTetra = 10;  // VTK_TETRA

void put_vtu(std::ostream& out, const TetMeshData& mesh) {
  std::vector<VtkSection> sections;
  sections.push_back({"PointData", "", {}});
  VtkSection cell_data{"CellData", "", {vtk_array("region", mesh.tet_region)}};
  for (const auto& [name, values] : mesh.tet_arrays) cell_data.arrays.push_back(vtk_array(name, values));
  sections.push_back(std::move(cell_data));
  sections.push_back({"Points", "", {vtk_array("Points", mesh.points)}});
  VtkSection cells{"Cells", "", vtk_cell_arrays(mesh.tets)};
  cells.arrays.push_back(vtk_uint8_array("types", std::vector<std::uint8_t>(mesh.tets.size(), kVtkTetra)));
  sections.push_back(std::move(cells));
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

}  // namespace detail

void write_vtu(const std::string& path, const TetMeshData& mesh) {
  check_tet_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { detail::put_vtu(out, mesh); });
}

void write_boundary_vtp(const std::string& path, const TetMeshData& mesh) {
  check_tet_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { detail::put_boundary_vtp(out, mesh); });
}

void write_vtu_with_boundary(const std::string& path, const std::string& boundary_path, const TetMeshData& mesh) {
  check_tet_mesh(mesh);
  detail::write_streams_atomically(
      {{path, [&mesh](std::ostream& out) { detail::put_vtu(out, mesh); }},
       {boundary_path, [&mesh](std::ostream& out) { detail::put_boundary_vtp(out, mesh); }}});
}

}  // namespace skinmesh::io
