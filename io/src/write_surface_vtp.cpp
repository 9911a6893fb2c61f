// VTK XML PolyData (.vtp) through our own checked VTK XML writer (vtk_xml_writer.hpp): binary,
// zlib-compressed, Float64 points, triangles as polys, point data `normal` (Float64 x3, also
// the Normals attribute so viewers shade with it) and `local_length_scale` (Float64), cell
// data `shell` (Int32). The array names are the ones ../shared/docs/mesh-conventions.md fixes.
// Every array is generated from the view as it is written.
#include <algorithm>
#include <cctype>
#include <climits>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "vtk_xml_writer.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace {

namespace fs = std::filesystem;

// The triangles of one piece of a partitioned mesh and the vertices they use, by global index.
struct Piece {
  int id = 0;
  const int* triangles = nullptr;  // ascending
  std::size_t triangle_count = 0;
  std::vector<int> vertices;       // ascending: local vertex i is global vertex vertices[i]
};

// Float64 tuples `components` wide: tuple i is source tuple map[i], or tuple i without a map.
detail::VtkArray tuples_array(const std::string& name, const double* source, std::size_t tuples, int components,
                              const std::vector<int>* map) {
  if (map == nullptr) return detail::vtk_array(name, source, tuples, components);
  const int* m = map->data();
  const auto c = static_cast<std::size_t>(components);
  return detail::vtk_generated_array<double>(name, components, map->size() * c, [source, m, c](std::size_t i) {
    return source[c * static_cast<std::size_t>(m[i / c]) + i % c];
  });
}

// Int32 values: value i is source[map[i]], or source[i] without a map.
detail::VtkArray ints_array(const std::string& name, const int* source, std::size_t count, const int* map) {
  if (map == nullptr) return detail::vtk_array(name, source, count);
  return detail::vtk_generated_array<std::int32_t>(name, 1, count, [source, map](std::size_t i) { return source[map[i]]; });
}

std::string piece_attributes(std::size_t points, std::size_t polys) {
  return "NumberOfPoints=\"" + std::to_string(points) +
         "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" + std::to_string(polys) +
         "\"";
}

// The .vtp of the whole mesh (piece null) or of one piece, whose vertices are renumbered by
// local (global index -> local index).
void put_vtp(std::ostream& out, const TriangleMeshView& mesh, const Piece* piece, const std::vector<int>* local) {
  const std::vector<int>* vertices = piece ? &piece->vertices : nullptr;
  const int* triangles = piece ? piece->triangles : nullptr;
  const std::size_t points = piece ? piece->vertices.size() : mesh.vertex_count;
  const std::size_t polys = piece ? piece->triangle_count : mesh.triangle_count;
  std::vector<detail::VtkSection> sections;
  detail::VtkSection point_data{"PointData", mesh.normals ? "Normals=\"normal\"" : "", {}};
  if (piece) {
    const int* global = piece->vertices.data();
    point_data.arrays.push_back(detail::vtk_generated_array<std::int64_t>(
        "global_id", 1, points, [global](std::size_t i) { return global[i]; }));
  }
  if (mesh.normals) point_data.arrays.push_back(tuples_array("normal", mesh.normals, points, 3, vertices));
  if (mesh.local_length_scale)
    point_data.arrays.push_back(tuples_array("local_length_scale", mesh.local_length_scale, points, 1, vertices));
  sections.push_back(std::move(point_data));
  detail::VtkSection cell_data{"CellData", "", {}};
  if (mesh.shell) cell_data.arrays.push_back(ints_array("shell", mesh.shell, polys, triangles));
  if (piece) {
    const int id = piece->id;
    cell_data.arrays.push_back(detail::vtk_generated_array<std::int32_t>("piece", 1, polys, [id](std::size_t) { return id; }));
  }
  sections.push_back(std::move(cell_data));
  sections.push_back({"Points", "", {tuples_array("Points", mesh.xyz, points, 3, vertices)}});
  const int* corners = mesh.triangles;
  if (piece) {
    const int* l = local->data();
    sections.push_back({"Polys", "", detail::vtk_cell_arrays(polys, 3, [corners, triangles, l](std::size_t i) {
                          return l[corners[3 * static_cast<std::size_t>(triangles[i / 3]) + i % 3]];
                        })});
  } else {
    sections.push_back({"Polys", "", detail::vtk_cell_arrays(polys, 3, [corners](std::size_t i) { return corners[i]; })});
  }
  detail::write_vtk_xml(out, "PolyData", piece_attributes(points, polys), sections);
}

}  // namespace

void write_vtp(const std::string& path, const TriangleMeshView& mesh) {
  check_triangle_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { put_vtp(out, mesh, nullptr, nullptr); });
}

}  // namespace skinmesh::io
