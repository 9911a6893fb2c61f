// VTK XML PolyData (.vtp) through our own checked VTK XML writer (vtk_xml_writer.hpp): binary,
// zlib-compressed, Float64 points, triangles as polys, point data `normal` (Float64 x3, also
// the Normals attribute so viewers shade with it) and `local_length_scale` (Float64), cell
// data `shell` (Int32). The array names are the ones ../shared/docs/mesh-conventions.md fixes.
#include <string>
#include <vector>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "vtk_xml_writer.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

void write_vtp(const std::string& path, const TriangleMeshData& mesh) {
  check_triangle_mesh(mesh);
  std::vector<detail::VtkSection> sections;
  detail::VtkSection point_data{"PointData", mesh.normals.empty() ? "" : "Normals=\"normal\"", {}};
  if (!mesh.normals.empty()) point_data.arrays.push_back(detail::vtk_array("normal", mesh.normals));
  if (!mesh.local_length_scale.empty())
    point_data.arrays.push_back(detail::vtk_array("local_length_scale", mesh.local_length_scale));
  sections.push_back(std::move(point_data));
  detail::VtkSection cell_data{"CellData", "", {}};
  if (!mesh.shell.empty()) cell_data.arrays.push_back(detail::vtk_array("shell", mesh.shell));
  sections.push_back(std::move(cell_data));
  sections.push_back({"Points", "", {detail::vtk_array("Points", mesh.vertices)}});
  sections.push_back({"Polys", "", detail::vtk_cell_arrays(mesh.triangles)});
  const std::string piece = "NumberOfPoints=\"" + std::to_string(mesh.vertices.size()) +
                            "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" +
                            std::to_string(mesh.triangles.size()) + "\"";
  detail::write_stream_atomically(
      path, [&](std::ostream& out) { detail::write_vtk_xml(out, "PolyData", piece, sections); });
}

}  // namespace skinmesh::io
