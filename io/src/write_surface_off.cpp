// OFF: "OFF", the counts "V F 0", one "x y z" line per vertex and "3 a b c" per triangle.
// No comment lines: several OFF readers do not accept them.
#include <ostream>
#include <string>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace {

void put_off(std::ostream& out, const TriangleMeshView& mesh) {
  out << "OFF\n" << mesh.vertex_count << ' ' << mesh.triangle_count << " 0\n";
  for (std::size_t i = 0; i < mesh.vertex_count; ++i) {
    detail::put_point(out, mesh.xyz + 3 * i);
    out << '\n';
  }
  for (std::size_t t = 0; t < mesh.triangle_count; ++t) {
    const int* v = mesh.triangles + 3 * t;
    out << "3 " << v[0] << ' ' << v[1] << ' ' << v[2] << '\n';
  }
}

}  // namespace

void write_off(const std::string& path, const TriangleMeshView& mesh) {
  check_triangle_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { put_off(out, mesh); });
}

}  // namespace skinmesh::io
