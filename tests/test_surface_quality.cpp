// Tests of surface_quality() and self_intersects() on small meshes whose figures are known by
// hand: tetrahedron, octahedron, a parametric torus, two cubes, a cube with a cavity, and broken
// meshes (a hole, non-manifold edges and vertices, a flipped triangle, overlapping tetrahedra).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "skinmesh/surface/surface_quality.hpp"

namespace s = skinmesh::surface;
using s::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Appends the vertices and triangles of part to mesh, as shell `shell`.
void append(s::SurfaceMesh& mesh, const s::SurfaceMesh& part, int shell) {
  const int offset = static_cast<int>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), part.vertices.begin(), part.vertices.end());
  for (const auto& t : part.triangles) {
    mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    mesh.triangle_shell.push_back(shell);
  }
}

s::SurfaceMesh translated(s::SurfaceMesh mesh, const Vec3& by) {
  for (Vec3& p : mesh.vertices) p += by;
  return mesh;
}

s::SurfaceMesh reversed(s::SurfaceMesh mesh) {
  for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

// Corner tetrahedron 0, e_x, e_y, e_z, outward.
s::SurfaceMesh tetrahedron() {
  s::SurfaceMesh m;
  m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

// Octahedron with corners +-e_i scaled by r, outward.
s::SurfaceMesh octahedron(double r = 1.0) {
  s::SurfaceMesh m;
  m.vertices = {Vec3(r, 0, 0), Vec3(-r, 0, 0), Vec3(0, r, 0), Vec3(0, -r, 0), Vec3(0, 0, r), Vec3(0, 0, -r)};
  m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return m;
}

// Axis-aligned cube [0, side]^3, each face split along a diagonal, outward.
s::SurfaceMesh cube(double side) {
  s::SurfaceMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(side * (i & 1), side * ((i >> 1) & 1), side * ((i >> 2) & 1));
  // Quads counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

// Torus with radii R > r, n steps around the axis and k around the tube, outward.
s::SurfaceMesh torus(double R, double r, int n, int k) {
  s::SurfaceMesh m;
  for (int i = 0; i < n; ++i) {
    const double u = 2 * kPi * i / n;
    for (int j = 0; j < k; ++j) {
      const double v = 2 * kPi * j / k;
      m.vertices.emplace_back((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u),
                              r * std::sin(v));
    }
  }
  const auto id = [n, k](int i, int j) { return ((i + n) % n) * k + (j + k) % k; };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < k; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

void expect_closed_manifold(const s::MeshTopologyFigures& f) {
  EXPECT_TRUE(f.closed);
  EXPECT_TRUE(f.edge_manifold);
  EXPECT_TRUE(f.vertex_manifold);
  EXPECT_TRUE(f.consistently_oriented);
  EXPECT_EQ(f.boundary_edges, 0u);
  EXPECT_EQ(f.non_manifold_edges, 0u);
  EXPECT_EQ(f.non_manifold_vertices, 0u);
  EXPECT_EQ(f.misoriented_edges, 0u);
}

void expect_counts(const s::MeshTopologyFigures& f, std::size_t v, std::size_t e, std::size_t t, int chi) {
  EXPECT_EQ(f.vertices, v);
  EXPECT_EQ(f.edges, e);
  EXPECT_EQ(f.triangles, t);
  EXPECT_EQ(f.euler_characteristic, chi);
}

std::size_t histogram_total(const s::SurfaceQuality& q) {
  std::size_t total = 0;
  for (const std::size_t n : q.min_angle_histogram) total += n;
  return total;
}

}  // namespace

TEST(SurfaceQuality, Tetrahedron) {
  const s::SurfaceQuality q = s::surface_quality(tetrahedron());
  ASSERT_EQ(q.shells.size(), 1u);
  const s::MeshTopologyFigures& f = q.shells[0].topology;
  expect_counts(f, 4, 6, 4, 2);
  expect_closed_manifold(f);
  EXPECT_EQ(f.components, 1u);
  EXPECT_EQ(f.genus, 0);
  // Three right isosceles faces (45, 45, 90) and one equilateral face.
  EXPECT_NEAR(q.min_angle, 45.0, 1e-12);
  EXPECT_NEAR(q.max_angle, 90.0, 1e-12);
  EXPECT_NEAR(q.mean_min_angle, (3 * 45.0 + 60.0) / 4, 1e-12);
  EXPECT_EQ(q.min_angle_histogram[9], 3u);
  EXPECT_EQ(q.min_angle_histogram[11], 1u);
  EXPECT_EQ(histogram_total(q), 4u);
  EXPECT_EQ(q.percent_min_angle_below_20, 0.0);
  EXPECT_EQ(q.percent_min_angle_below_30, 0.0);
  EXPECT_NEAR(q.max_edge_ratio, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(q.area, 1.5 + std::sqrt(3.0) / 2, 1e-12);
  EXPECT_NEAR(q.volume, 1.0 / 6, 1e-12);
  EXPECT_NEAR(q.shells[0].volume, 1.0 / 6, 1e-12);
  EXPECT_EQ(q.degenerate_triangles, 0u);
  EXPECT_EQ(q.unused_vertices, 0u);
  EXPECT_FALSE(s::self_intersects(tetrahedron()));
}

TEST(SurfaceQuality, Octahedron) {
  const s::SurfaceQuality q = s::surface_quality(octahedron(2.0));
  const s::MeshTopologyFigures& f = q.shells[0].topology;
  expect_counts(f, 6, 12, 8, 2);
  expect_closed_manifold(f);
  EXPECT_EQ(f.genus, 0);
  EXPECT_NEAR(q.min_angle, 60.0, 1e-12);
  EXPECT_NEAR(q.max_angle, 60.0, 1e-12);
  EXPECT_EQ(q.min_angle_histogram[11], 8u);
  EXPECT_NEAR(q.max_edge_ratio, 1.0, 1e-12);
  // Edge 2 sqrt(2): each face sqrt(3)/4 * 8; volume 4/3 r^3.
  EXPECT_NEAR(q.area, 8 * std::sqrt(3.0) / 4 * 8, 1e-12);
  EXPECT_NEAR(q.volume, 4.0 / 3 * 8, 1e-12);
  EXPECT_FALSE(s::self_intersects(octahedron()));
}

TEST(SurfaceQuality, TorusHasGenusOne) {
  const int n = 24, k = 12;
  const s::SurfaceMesh mesh = torus(3.0, 1.0, n, k);
  const s::SurfaceQuality q = s::surface_quality(mesh);
  const s::MeshTopologyFigures& f = q.shells[0].topology;
  expect_counts(f, n * k, 3 * n * k, 2 * n * k, 0);
  expect_closed_manifold(f);
  EXPECT_EQ(f.components, 1u);
  EXPECT_EQ(f.genus, 1);
  // The inscribed polyhedron is a little smaller than the torus (2 pi^2 R r^2).
  const double exact = 2 * kPi * kPi * 3.0;
  EXPECT_GT(q.volume, 0.9 * exact);
  EXPECT_LT(q.volume, exact);
  EXPECT_FALSE(s::self_intersects(mesh));
}

TEST(SurfaceQuality, VolumeDoesNotDependOnPosition) {
  const s::SurfaceQuality here = s::surface_quality(torus(3.0, 1.0, 24, 12));
  const s::SurfaceQuality far = s::surface_quality(translated(torus(3.0, 1.0, 24, 12), Vec3(1e4, -5e3, 2.5e3)));
  EXPECT_NEAR(far.volume, here.volume, 1e-9 * here.volume);
  EXPECT_NEAR(far.area, here.area, 1e-9 * here.area);
}

TEST(SurfaceQuality, TwoDisjointCubes) {
  s::SurfaceMesh mesh;
  append(mesh, cube(1.0), 0);
  append(mesh, translated(cube(2.0), Vec3(5, 0, 0)), 1);
  const s::SurfaceQuality q = s::surface_quality(mesh);
  ASSERT_EQ(q.shells.size(), 2u);
  for (const s::ShellQuality& shell : q.shells) {
    expect_counts(shell.topology, 8, 18, 12, 2);
    expect_closed_manifold(shell.topology);
    EXPECT_EQ(shell.topology.genus, 0);
  }
  EXPECT_NEAR(q.shells[0].area, 6.0, 1e-12);
  EXPECT_NEAR(q.shells[1].area, 24.0, 1e-12);
  EXPECT_NEAR(q.shells[0].volume, 1.0, 1e-12);
  EXPECT_NEAR(q.shells[1].volume, 8.0, 1e-12);
  EXPECT_NEAR(q.volume, 9.0, 1e-12);
  // All triangles together: two pieces, chi 4, total genus 0.
  expect_counts(q.topology, 16, 36, 24, 4);
  EXPECT_EQ(q.topology.components, 2u);
  EXPECT_EQ(q.topology.genus, 0);
  EXPECT_NEAR(q.min_angle, 45.0, 1e-12);
  EXPECT_NEAR(q.max_angle, 90.0, 1e-12);
  EXPECT_EQ(q.min_angle_histogram[9], 24u);
  EXPECT_NEAR(q.max_edge_ratio, std::sqrt(2.0), 1e-12);
  EXPECT_FALSE(s::self_intersects(mesh));
}

TEST(SurfaceQuality, CavityShellSubtractsItsVolume) {
  // A cube of side 4 with a cube of side 1 removed from its inside; the cavity's triangles face
  // into the cavity, as the mesher orients them.
  s::SurfaceMesh mesh;
  append(mesh, cube(4.0), 0);
  append(mesh, reversed(translated(cube(1.0), Vec3(1.5, 1.5, 1.5))), 1);
  const s::SurfaceQuality q = s::surface_quality(mesh);
  EXPECT_NEAR(q.shells[0].volume, 64.0, 1e-12);
  EXPECT_NEAR(q.shells[1].volume, -1.0, 1e-12);
  EXPECT_NEAR(q.volume, 63.0, 1e-12);
  EXPECT_NEAR(q.area, 96.0 + 6.0, 1e-12);
  expect_closed_manifold(q.shells[1].topology);
  EXPECT_EQ(q.shells[1].topology.genus, 0);
  EXPECT_FALSE(s::self_intersects(mesh));
}

TEST(SurfaceQuality, ShellsWithoutTrianglesAreListed) {
  s::SurfaceMesh mesh = octahedron();
  mesh.shells.resize(3);
  const s::SurfaceQuality q = s::surface_quality(mesh);
  ASSERT_EQ(q.shells.size(), 3u);
  EXPECT_EQ(q.shells[0].topology.triangles, 8u);
  EXPECT_EQ(q.shells[2].topology.triangles, 0u);
  EXPECT_EQ(q.shells[2].topology.euler_characteristic, 0);
  EXPECT_FALSE(q.shells[2].topology.closed);
  EXPECT_FALSE(q.shells[2].topology.genus.has_value());
}

TEST(SurfaceQuality, MeshWithAHole) {
  s::SurfaceMesh mesh = octahedron();
  mesh.triangles.pop_back();
  const s::SurfaceQuality q = s::surface_quality(mesh);
  const s::MeshTopologyFigures& f = q.shells[0].topology;
  expect_counts(f, 6, 12, 7, 1);
  EXPECT_EQ(f.boundary_edges, 3u);
  EXPECT_FALSE(f.closed);
  EXPECT_FALSE(f.edge_manifold);
  EXPECT_TRUE(f.vertex_manifold);  // the corners of the hole are fans, not cycles
  EXPECT_TRUE(f.consistently_oriented);
  EXPECT_FALSE(f.genus.has_value());
}

TEST(SurfaceQuality, TrianglesSharingOnlyAVertex) {
  s::SurfaceMesh mesh;
  mesh.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(-1, 0, 0), Vec3(0, -1, 0)};
  mesh.triangles = {{0, 1, 2}, {0, 3, 4}};
  const s::MeshTopologyFigures f = s::surface_quality(mesh).shells[0].topology;
  expect_counts(f, 5, 6, 2, 1);
  EXPECT_EQ(f.non_manifold_vertices, 1u);
  EXPECT_FALSE(f.vertex_manifold);
  EXPECT_EQ(f.non_manifold_edges, 0u);
  EXPECT_EQ(f.components, 1u);
  // They meet only in their shared vertex.
  EXPECT_FALSE(s::self_intersects(mesh));
}

TEST(SurfaceQuality, ThreeTrianglesOnOneEdge) {
  s::SurfaceMesh mesh;
  mesh.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1)};
  mesh.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  const s::MeshTopologyFigures f = s::surface_quality(mesh).shells[0].topology;
  expect_counts(f, 5, 7, 3, 1);
  EXPECT_EQ(f.non_manifold_edges, 1u);
  EXPECT_FALSE(f.edge_manifold);
  EXPECT_EQ(f.misoriented_edges, 1u);  // used twice one way, once the other
  EXPECT_EQ(f.non_manifold_vertices, 2u);
  // Split along the shared edge, the triangles touch there: documented as an intersection.
  EXPECT_TRUE(s::self_intersects(mesh));
}

TEST(SurfaceQuality, TetrahedraSharingAVertexAreNotAManifold) {
  s::SurfaceMesh mesh = tetrahedron();
  // The second one mirrored through the origin (mirroring flips the orientation back), so both
  // meet at vertex 0 only.
  const s::SurfaceMesh other = reversed(tetrahedron());
  mesh.vertices.push_back(Vec3(-1, 0, 0));
  mesh.vertices.push_back(Vec3(0, -1, 0));
  mesh.vertices.push_back(Vec3(0, 0, -1));
  for (auto t : other.triangles) {
    for (int& v : t) v = v == 0 ? 0 : v + 3;
    mesh.triangles.push_back(t);
  }
  const s::MeshTopologyFigures f = s::surface_quality(mesh).shells[0].topology;
  expect_counts(f, 7, 12, 8, 3);
  EXPECT_TRUE(f.closed);
  EXPECT_TRUE(f.edge_manifold);
  EXPECT_TRUE(f.consistently_oriented);
  EXPECT_EQ(f.non_manifold_vertices, 1u);
  EXPECT_FALSE(f.genus.has_value());
  EXPECT_NEAR(s::surface_quality(mesh).volume, 2.0 / 6, 1e-12);
  // Split at the shared vertex (two closed umbrellas), they touch there: documented as an
  // intersection.
  EXPECT_TRUE(s::self_intersects(mesh));
}

TEST(SurfaceQuality, FlippedTriangle) {
  s::SurfaceMesh mesh = octahedron();
  std::swap(mesh.triangles[3][1], mesh.triangles[3][2]);
  const s::SurfaceQuality q = s::surface_quality(mesh);
  const s::MeshTopologyFigures& f = q.shells[0].topology;
  expect_counts(f, 6, 12, 8, 2);
  EXPECT_TRUE(f.closed);
  EXPECT_TRUE(f.edge_manifold);
  EXPECT_TRUE(f.vertex_manifold);
  EXPECT_EQ(f.misoriented_edges, 3u);
  EXPECT_FALSE(f.consistently_oriented);
  EXPECT_FALSE(f.genus.has_value());
  // One of eight equal cones now counts negatively.
  EXPECT_NEAR(q.volume, 4.0 / 3 * (6.0 / 8), 1e-12);
  EXPECT_FALSE(s::self_intersects(mesh));  // orientation is no intersection
}

TEST(SurfaceQuality, OverlappingTetrahedraSelfIntersect) {
  s::SurfaceMesh mesh;
  append(mesh, tetrahedron(), 0);
  append(mesh, translated(tetrahedron(), Vec3(0.2, 0.2, 0.2)), 1);
  EXPECT_TRUE(s::self_intersects(mesh));
  // Each shell is still a perfect closed surface: only geometry reveals the overlap.
  const s::SurfaceQuality q = s::surface_quality(mesh);
  expect_closed_manifold(q.shells[0].topology);
  expect_closed_manifold(q.shells[1].topology);
  expect_closed_manifold(q.topology);
}

TEST(SurfaceQuality, AngleHistogramAndEdgeRatio) {
  // Right triangles with legs 1 and 2 (smallest angle atan(1/2) = 26.57 deg) and legs 1 and 4
  // (atan(1/4) = 14.04 deg).
  s::SurfaceMesh mesh;
  mesh.vertices = {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 1, 0), Vec3(10, 0, 0), Vec3(14, 0, 0), Vec3(10, 1, 0)};
  mesh.triangles = {{0, 1, 2}, {3, 4, 5}};
  const s::SurfaceQuality q = s::surface_quality(mesh);
  EXPECT_EQ(q.min_angle_histogram[5], 1u);
  EXPECT_EQ(q.min_angle_histogram[2], 1u);
  EXPECT_EQ(histogram_total(q), 2u);
  EXPECT_NEAR(q.min_angle, std::atan(0.25) * 180 / kPi, 1e-12);
  EXPECT_NEAR(q.max_angle, 90.0, 1e-12);
  EXPECT_NEAR(q.mean_min_angle, (std::atan(0.5) + std::atan(0.25)) * 90 / kPi, 1e-12);
  EXPECT_EQ(q.percent_min_angle_below_20, 50.0);
  EXPECT_EQ(q.percent_min_angle_below_30, 100.0);
  EXPECT_NEAR(q.max_edge_ratio, std::sqrt(17.0), 1e-12);
  EXPECT_NEAR(q.area, 1.0 + 2.0, 1e-12);
}

TEST(SurfaceQuality, DegenerateTriangles) {
  s::SurfaceMesh mesh;
  mesh.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(0, 1, 0)};
  mesh.triangles = {{0, 1, 2}, {0, 1, 3}};
  const s::SurfaceQuality q = s::surface_quality(mesh);
  EXPECT_EQ(q.degenerate_triangles, 1u);
  EXPECT_NEAR(q.min_angle, 0.0, 1e-12);
  EXPECT_NEAR(q.max_angle, 180.0, 1e-12);
  EXPECT_TRUE(s::self_intersects(mesh));

  mesh.vertices.push_back(Vec3(0, 1, 0));  // a second vertex at the same place: zero-length edge
  mesh.triangles = {{0, 3, 4}};
  EXPECT_EQ(s::surface_quality(mesh).max_edge_ratio, std::numeric_limits<double>::infinity());
  EXPECT_EQ(s::surface_quality(mesh).unused_vertices, 2u);
}

TEST(SurfaceQuality, RejectsBadIndices) {
  s::SurfaceMesh mesh = octahedron();
  mesh.triangles[0][1] = 6;
  EXPECT_THROW(s::surface_quality(mesh), std::invalid_argument);
  mesh = octahedron();
  mesh.triangle_shell.assign(8, 0);
  mesh.triangle_shell[2] = -1;
  EXPECT_THROW(s::surface_quality(mesh), std::invalid_argument);
  mesh.triangle_shell.pop_back();
  EXPECT_THROW(s::surface_quality(mesh), std::invalid_argument);
}

TEST(SurfaceQuality, EmptyMesh) {
  const s::SurfaceQuality q = s::surface_quality(s::SurfaceMesh{});
  EXPECT_TRUE(q.shells.empty());
  EXPECT_EQ(q.topology.triangles, 0u);
  EXPECT_EQ(q.area, 0.0);
  EXPECT_EQ(q.min_angle, 0.0);
  EXPECT_FALSE(s::self_intersects(s::SurfaceMesh{}));
}
