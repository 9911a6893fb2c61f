// MEDIT .mesh output (ASCII, MeshVersionFormatted 2): 1-based indices, the region id as each
// tetrahedron's reference and the boundary id as each triangle's. Second-order meshes use the
// TrianglesP2 and TetrahedraP2 keywords, whose node order (libMeshb's) is VTK's.
#include <array>
#include <ostream>
#include <string>

#include "skinmesh/io/volume_mesh_io.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace {

// One element line: its nodes 1-based, then its reference.
template <std::size_t N>
void put_element(std::ostream& out, const std::array<int, N>& nodes, int reference) {
  for (int v : nodes) out << v + 1 << ' ';
  out << reference << '\n';
}

void write_body(std::ostream& out, const TetMeshData& mesh) {
  out << "MeshVersionFormatted 2\nDimension 3\n";
  out << "Vertices\n" << mesh.points.size() << '\n';
  for (const auto& p : mesh.points) {
    detail::put_point(out, p);
    out << " 0\n";
  }
  const bool p2 = mesh.order == 2;
  out << (p2 ? "TrianglesP2\n" : "Triangles\n") << mesh.triangles.size() << '\n';
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (p2) put_element(out, mesh.triangles6[t], mesh.triangle_boundary[t]);
    else put_element(out, mesh.triangles[t], mesh.triangle_boundary[t]);
  }
  out << (p2 ? "TetrahedraP2\n" : "Tetrahedra\n") << mesh.tets.size() << '\n';
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    if (p2) put_element(out, mesh.tets10[t], mesh.tet_region[t]);
    else put_element(out, mesh.tets[t], mesh.tet_region[t]);
  }
  out << "End\n";
}

}  // namespace

void write_medit(const std::string& path, const TetMeshData& mesh) {
  check_tet_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { write_body(out, mesh); });
}

}  // namespace skinmesh::io
