// Binary little-endian PLY: vertices as doubles (x y z, then nx ny nz when normals are given)
// so coordinates survive exactly, faces as a uchar count and three int indices. Written straight
// from the view through a buffer (BinaryWriter), with no copy of the mesh.
#include <cstdint>
#include <ostream>
#include <string>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace {

void put_ply_header(std::ostream& out, const TriangleMeshView& mesh) {
  out << "ply\n"
         "format binary_little_endian 1.0\n"
         "comment SkinMesh surface, Angstrom\n"
         "element vertex "
      << mesh.vertex_count
      << "\n"
         "property double x\n"
         "property double y\n"
         "property double z\n";
  if (mesh.normals != nullptr) {
    out << "property double nx\n"
           "property double ny\n"
           "property double nz\n";
  }
  out << "element face " << mesh.triangle_count
      << "\n"
         "property list uchar int vertex_indices\n"
         "end_header\n";
}

void put_ply_vertices(detail::BinaryWriter& out, const TriangleMeshView& mesh) {
  for (std::size_t i = 0; i < mesh.vertex_count; ++i) {
    for (int d = 0; d < 3; ++d) out.put(mesh.xyz[3 * i + d]);
    if (mesh.normals == nullptr) continue;
    for (int d = 0; d < 3; ++d) out.put(mesh.normals[3 * i + d]);
  }
}

void put_ply_faces(detail::BinaryWriter& out, const TriangleMeshView& mesh) {
  for (std::size_t t = 0; t < mesh.triangle_count; ++t) {
    out.put(std::uint8_t{3});
    for (int k = 0; k < 3; ++k) out.put(static_cast<std::int32_t>(mesh.triangles[3 * t + k]));
  }
}

}  // namespace

void write_ply(const std::string& path, const TriangleMeshView& mesh) {
  check_triangle_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) {
    put_ply_header(out, mesh);
    detail::BinaryWriter binary(out);
    put_ply_vertices(binary, mesh);
    put_ply_faces(binary, mesh);
    binary.flush();
  });
}

}  // namespace skinmesh::io
