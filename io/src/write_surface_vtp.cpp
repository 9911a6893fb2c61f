// VTK XML PolyData (.vtp) through our own checked VTK XML writer (vtk_xml_writer.hpp): binary,
// zlib-compressed, Float64 points, triangles as polys, point data `normal` (Float64 x3, also
// the Normals attribute so viewers shade with it) and `local_length_scale` (Float64), cell
// data `shell` (Int32). The array names are the ones ../shared/docs/mesh-conventions.md fixes.
// Also the partitioned form (vtk_pieces.hpp): a .pvtp index over one .vtp per piece, each
// piece with its own vertices and their global ids. Every array is generated from the view as
// it is written.
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "vtk_pieces.hpp"
#include "vtk_xml_writer.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace {

std::string piece_attributes(std::size_t points, std::size_t polys) {
  return "NumberOfPoints=\"" + std::to_string(points) +
         "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" + std::to_string(polys) +
         "\"";
}

// The sections of the whole mesh's .vtp (piece null) or of one piece's, whose vertices are
// renumbered by local (global index -> local index).
std::vector<detail::VtkSection> vtp_sections(const TriangleMeshView& mesh, const detail::VtkPiece* piece,
                                             const std::vector<int>* local) {
  const int* vertices = piece ? piece->points.data() : nullptr;
  const int* triangles = piece ? piece->cells : nullptr;
  const std::size_t points = piece ? piece->points.size() : mesh.vertex_count;
  const std::size_t polys = piece ? piece->cell_count : mesh.triangle_count;
  std::vector<detail::VtkSection> sections;
  detail::VtkSection point_data{"PointData", mesh.normals ? "Normals=\"normal\"" : "", {}};
  if (piece) point_data.arrays.push_back(detail::global_id_array(*piece));
  if (mesh.normals) point_data.arrays.push_back(detail::gathered_tuples("normal", mesh.normals, points, 3, vertices));
  if (mesh.local_length_scale) {
    point_data.arrays.push_back(
        detail::gathered_tuples("local_length_scale", mesh.local_length_scale, points, 1, vertices));
  }
  sections.push_back(std::move(point_data));
  detail::VtkSection cell_data{"CellData", "", {}};
  if (mesh.shell) cell_data.arrays.push_back(detail::gathered_ints("shell", mesh.shell, polys, triangles));
  if (piece) cell_data.arrays.push_back(detail::piece_id_array(*piece));
  sections.push_back(std::move(cell_data));
  sections.push_back({"Points", "", {detail::gathered_tuples("Points", mesh.xyz, points, 3, vertices)}});
  const int* corners = mesh.triangles;
  sections.push_back({"Polys", "",
                      piece ? detail::piece_cell_arrays(*piece, corners, 3, *local)
                            : detail::vtk_cell_arrays(polys, 3, [corners](std::size_t i) { return corners[i]; })});
  return sections;
}

}  // namespace

void write_vtp(const std::string& path, const TriangleMeshView& mesh) {
  check_triangle_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) {
    detail::write_vtk_xml(out, "PolyData", piece_attributes(mesh.vertex_count, mesh.triangle_count),
                          vtp_sections(mesh, nullptr, nullptr));
  });
}

void write_partitioned_vtp(const std::string& pvtp_path, const TriangleMeshView& mesh,
                           const std::vector<int>& piece_of_triangle, int pieces) {
  check_triangle_mesh(mesh);
  detail::VtkPiecesSpec spec;
  spec.dataset = "PolyData";
  spec.points = mesh.vertex_count;
  spec.cells = mesh.triangle_count;
  spec.nodes = mesh.triangles;
  spec.nodes_per_cell = 3;
  spec.piece_attributes = [](const detail::VtkPiece& piece) {
    return piece_attributes(piece.points.size(), piece.cell_count);
  };
  spec.sections = [&mesh](const detail::VtkPiece& piece, const std::vector<int>& local) {
    return vtp_sections(mesh, &piece, &local);
  };
  detail::write_vtk_pieces(pvtp_path, spec, piece_of_triangle, pieces);
}

}  // namespace skinmesh::io
