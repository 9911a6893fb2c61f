// OFF: "OFF", the counts "V F 0", one "x y z" line per vertex and "3 a b c" per triangle.
// No comment lines: several OFF readers do not accept them.
#include <ostream>
#include <string>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace {

void put_off(std::ostream& out, const TriangleMeshData& mesh) {
  out << "OFF\n" << mesh.vertices.size() << ' ' << mesh.triangles.size() << " 0\n";
  for (const auto& p : mesh.vertices) {
    detail::put_point(out, p);
    out << '\n';
  }
  for (const auto& t : mesh.triangles) out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
}

}  // namespace

void write_off(const std::string& path, const TriangleMeshData& mesh) {
  check_triangle_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { put_off(out, mesh); });
}

}  // namespace skinmesh::io
