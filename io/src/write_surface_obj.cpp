// Wavefront OBJ: "v x y z" per vertex, "vn nx ny nz" per vertex when normals are given, and
// "f a//a b//b c//c" (1-based; vertex and normal share the index) or "f a b c" per triangle.
#include <array>
#include <ostream>
#include <string>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace {

void put_vector_line(std::ostream& out, const char* tag, const std::array<double, 3>& v) {
  out << tag << ' ';
  detail::put_point(out, v);
  out << '\n';
}

void put_face_line(std::ostream& out, const std::array<int, 3>& t, bool with_normals) {
  out << 'f';
  for (const int v : t) {
    out << ' ' << v + 1;
    if (with_normals) out << "//" << v + 1;
  }
  out << '\n';
}

void put_obj(std::ostream& out, const TriangleMeshData& mesh) {
  out << "# SkinMesh surface: " << mesh.vertices.size() << " vertices, " << mesh.triangles.size()
      << " triangles, Angstrom\n";
  for (const auto& p : mesh.vertices) put_vector_line(out, "v", p);
  for (const auto& n : mesh.normals) put_vector_line(out, "vn", n);
  const bool with_normals = !mesh.normals.empty();
  for (const auto& t : mesh.triangles) put_face_line(out, t, with_normals);
}

}  // namespace

void write_obj(const std::string& path, const TriangleMeshData& mesh) {
  check_triangle_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { put_obj(out, mesh); });
}

}  // namespace skinmesh::io
