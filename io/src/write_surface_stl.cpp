// Binary STL: an 80-byte header, the triangle count (uint32) and per triangle the unit facet
// normal, its three corners (float32 each) and a zero attribute word. STL has no shared
// vertices and only single precision: it is for viewers and printers, not for solvers.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace {

using Point = std::array<double, 3>;

// Unit normal of the triangle abc by the right-hand rule; zero for a degenerate triangle.
Point facet_normal(const double* a, const double* b, const double* c) {
  const Point u{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const Point v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const Point n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (length == 0.0) return {0.0, 0.0, 0.0};
  return {n[0] / length, n[1] / length, n[2] / length};
}

void put_float3(detail::BinaryWriter& out, const double* p) {
  for (int d = 0; d < 3; ++d) out.put(static_cast<float>(p[d]));
}

// The header must not start with "solid": readers take such files for ASCII STL.
void put_stl_header(detail::BinaryWriter& out, std::uint32_t triangles) {
  std::string header = "SkinMesh binary STL, Angstrom";
  header.resize(80, ' ');
  out.put_bytes(header.data(), header.size());
  out.put(triangles);
}

void put_stl(std::ostream& stream, const TriangleMeshView& mesh) {
  detail::BinaryWriter out(stream);
  put_stl_header(out, static_cast<std::uint32_t>(mesh.triangle_count));
  for (std::size_t t = 0; t < mesh.triangle_count; ++t) {
    const double* a = mesh.xyz + 3 * static_cast<std::size_t>(mesh.triangles[3 * t]);
    const double* b = mesh.xyz + 3 * static_cast<std::size_t>(mesh.triangles[3 * t + 1]);
    const double* c = mesh.xyz + 3 * static_cast<std::size_t>(mesh.triangles[3 * t + 2]);
    put_float3(out, facet_normal(a, b, c).data());
    put_float3(out, a);
    put_float3(out, b);
    put_float3(out, c);
    out.put(std::uint16_t{0});
  }
  out.flush();
}

}  // namespace

void write_stl(const std::string& path, const TriangleMeshView& mesh) {
  check_triangle_mesh(mesh);
  if (mesh.triangle_count > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("cannot write " + path + ": too many triangles for binary STL");
  }
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { put_stl(out, mesh); });
}

}  // namespace skinmesh::io
