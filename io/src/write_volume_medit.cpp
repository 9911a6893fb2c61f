// MEDIT .mesh output (ASCII, MeshVersionFormatted 2): 1-based indices, the region id as each
// tetrahedron's reference and the boundary id as each triangle's.
#include <ostream>
#include <string>

#include "skinmesh/io/volume_mesh_io.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace {

void write_body(std::ostream& out, const TetMeshData& mesh) {
  out << "MeshVersionFormatted 2\nDimension 3\n";
  out << "Vertices\n" << mesh.points.size() << '\n';
  for (const auto& p : mesh.points) {
    detail::put_point(out, p);
    out << " 0\n";
  }
  out << "Triangles\n" << mesh.triangles.size() << '\n';
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& v = mesh.triangles[t];
    out << v[0] + 1 << ' ' << v[1] + 1 << ' ' << v[2] + 1 << ' ' << mesh.triangle_boundary[t] << '\n';
  }
  out << "Tetrahedra\n" << mesh.tets.size() << '\n';
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    const auto& v = mesh.tets[t];
    out << v[0] + 1 << ' ' << v[1] + 1 << ' ' << v[2] + 1 << ' ' << v[3] + 1 << ' '
        << mesh.tet_region[t] << '\n';
  }
  out << "End\n";
}

}  // namespace

void write_medit(const std::string& path, const TetMeshData& mesh) {
  check_tet_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { write_body(out, mesh); });
}

}  // namespace skinmesh::io
