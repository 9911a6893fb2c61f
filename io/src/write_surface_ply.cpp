// Binary little-endian PLY: vertices as doubles (x y z, then nx ny nz when normals are given)
// so coordinates survive exactly, faces as a uchar count and three int indices.
#include <cstdint>
#include <ostream>
#include <string>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace {

void put_ply_header(std::ostream& out, const TriangleMeshData& mesh) {
  out << "ply\n"
         "format binary_little_endian 1.0\n"
         "comment SkinMesh surface, Angstrom\n"
         "element vertex "
      << mesh.vertices.size()
      << "\n"
         "property double x\n"
         "property double y\n"
         "property double z\n";
  if (!mesh.normals.empty()) {
    out << "property double nx\n"
           "property double ny\n"
           "property double nz\n";
  }
  out << "element face " << mesh.triangles.size()
      << "\n"
         "property list uchar int vertex_indices\n"
         "end_header\n";
}

void put_ply_vertices(std::ostream& out, const TriangleMeshData& mesh) {
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    for (const double x : mesh.vertices[i]) detail::put_little_endian(out, x);
    if (mesh.normals.empty()) continue;
    for (const double x : mesh.normals[i]) detail::put_little_endian(out, x);
  }
}

void put_ply_faces(std::ostream& out, const TriangleMeshData& mesh) {
  for (const auto& t : mesh.triangles) {
    detail::put_little_endian(out, std::uint8_t{3});
    for (const int v : t) detail::put_little_endian(out, static_cast<std::int32_t>(v));
  }
}

}  // namespace

void write_ply(const std::string& path, const TriangleMeshData& mesh) {
  check_triangle_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) {
    put_ply_header(out, mesh);
    put_ply_vertices(out, mesh);
    put_ply_faces(out, mesh);
  });
}

}  // namespace skinmesh::io
