// Wavefront OBJ: "v x y z" per vertex, "vn nx ny nz" per vertex when normals are given, and
// "f a//a b//b c//c" (1-based; vertex and normal share the index) or "f a b c" per triangle.
#include <ostream>
#include <string>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace {

// One "tag x y z" line per entry of values (three doubles each).
void put_vector_lines(std::ostream& out, const char* tag, const double* values, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    out << tag << ' ';
    detail::put_point(out, values + 3 * i);
    out << '\n';
  }
}

void put_face_line(std::ostream& out, const int* t, bool with_normals) {
  out << 'f';
  for (int k = 0; k < 3; ++k) {
    out << ' ' << t[k] + 1;
    if (with_normals) out << "//" << t[k] + 1;
  }
  out << '\n';
}

void put_obj(std::ostream& out, const TriangleMeshView& mesh) {
  out << "# SkinMesh surface: " << mesh.vertex_count << " vertices, " << mesh.triangle_count
      << " triangles, Angstrom\n";
  put_vector_lines(out, "v", mesh.xyz, mesh.vertex_count);
  const bool with_normals = mesh.normals != nullptr;
  if (with_normals) put_vector_lines(out, "vn", mesh.normals, mesh.vertex_count);
  for (std::size_t t = 0; t < mesh.triangle_count; ++t) put_face_line(out, mesh.triangles + 3 * t, with_normals);
}

}  // namespace

void write_obj(const std::string& path, const TriangleMeshView& mesh) {
  check_triangle_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { put_obj(out, mesh); });
}

}  // namespace skinmesh::io
