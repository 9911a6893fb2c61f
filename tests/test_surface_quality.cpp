// Tests of surface_quality() and self_intersects() on small meshes whose figures are known by
// hand: tetrahedron, octahedron, a parametric torus, two cubes, a cube with a cavity, and broken
// meshes (a hole, non-manifold edges and vertices, a flipped triangle, overlapping tetrahedra).
// Then the paths of the parallel implementation: neighbours that fold or cross, a triangle
// piercing a sphere, touching shells, perturbed spheres against the Surface_mesh reference,
// random triangle soups against brute-force counts, and one against two threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include <tbb/global_control.h>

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

s::SurfaceMesh scaled(s::SurfaceMesh mesh, double factor) {
  for (Vec3& p : mesh.vertices) p *= factor;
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

// Unit sphere: an icosahedron whose triangles are split in four `levels` times, outward.
s::SurfaceMesh icosphere(int levels) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  s::SurfaceMesh m;
  m.vertices = {Vec3(-1, g, 0), Vec3(1, g, 0), Vec3(-1, -g, 0), Vec3(1, -g, 0), Vec3(0, -1, g), Vec3(0, 1, g),
                Vec3(0, -1, -g), Vec3(0, 1, -g), Vec3(g, 0, -1), Vec3(g, 0, 1), Vec3(-g, 0, -1), Vec3(-g, 0, 1)};
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},   {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9},   {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (Vec3& p : m.vertices) p.normalize();
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> middle;
    const auto middle_of = [&m, &middle](int a, int b) {
      const auto [it, added] = middle.try_emplace(std::minmax(a, b), static_cast<int>(m.vertices.size()));
      if (added) m.vertices.push_back((m.vertices[a] + m.vertices[b]).normalized());
      return it->second;
    };
    std::vector<std::array<int, 3>> split;
    for (const auto& t : m.triangles) {
      const int ab = middle_of(t[0], t[1]), bc = middle_of(t[1], t[2]), ca = middle_of(t[2], t[0]);
      split.insert(split.end(), {{t[0], ab, ca}, {t[1], bc, ab}, {t[2], ca, bc}, {ab, bc, ca}});
    }
    m.triangles = std::move(split);
  }
  return m;
}

// self_intersects and the Surface_mesh reference agree, and say `expected`.
void expect_self_intersection(const s::SurfaceMesh& mesh, bool expected) {
  EXPECT_EQ(s::self_intersects(mesh), expected);
  EXPECT_EQ(s::self_intersects(mesh, s::surface_quality(mesh)), expected);
  EXPECT_EQ(s::self_intersects_through_surface_mesh(mesh), expected);
}

void expect_same_topology(const s::MeshTopologyFigures& a, const s::MeshTopologyFigures& b) {
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.edges, b.edges);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.components, b.components);
  EXPECT_EQ(a.euler_characteristic, b.euler_characteristic);
  EXPECT_EQ(a.genus, b.genus);
  EXPECT_EQ(a.boundary_edges, b.boundary_edges);
  EXPECT_EQ(a.non_manifold_edges, b.non_manifold_edges);
  EXPECT_EQ(a.non_manifold_vertices, b.non_manifold_vertices);
  EXPECT_EQ(a.misoriented_edges, b.misoriented_edges);
  EXPECT_EQ(a.closed, b.closed);
  EXPECT_EQ(a.edge_manifold, b.edge_manifold);
  EXPECT_EQ(a.vertex_manifold, b.vertex_manifold);
  EXPECT_EQ(a.consistently_oriented, b.consistently_oriented);
}

// Every figure equal, the floating-point ones to the bit.
void expect_same_quality(const s::SurfaceQuality& a, const s::SurfaceQuality& b) {
  ASSERT_EQ(a.shells.size(), b.shells.size());
  for (std::size_t i = 0; i < a.shells.size(); ++i) {
    expect_same_topology(a.shells[i].topology, b.shells[i].topology);
    EXPECT_EQ(a.shells[i].area, b.shells[i].area);
    EXPECT_EQ(a.shells[i].volume, b.shells[i].volume);
  }
  expect_same_topology(a.topology, b.topology);
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.unused_vertices, b.unused_vertices);
  EXPECT_EQ(a.degenerate_triangles, b.degenerate_triangles);
  EXPECT_EQ(a.min_angle, b.min_angle);
  EXPECT_EQ(a.max_angle, b.max_angle);
  EXPECT_EQ(a.mean_min_angle, b.mean_min_angle);
  EXPECT_EQ(a.min_angle_histogram, b.min_angle_histogram);
  EXPECT_EQ(a.percent_min_angle_below_20, b.percent_min_angle_below_20);
  EXPECT_EQ(a.percent_min_angle_below_30, b.percent_min_angle_below_30);
  EXPECT_EQ(a.max_edge_ratio, b.max_edge_ratio);
  EXPECT_EQ(a.area, b.area);
  EXPECT_EQ(a.volume, b.volume);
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

namespace {

// Edge, vertex and piece counts straight from their definitions, with a map of edge uses.
s::MeshTopologyFigures brute_force_counts(const std::vector<std::array<int, 3>>& triangles) {
  std::map<std::pair<int, int>, std::pair<int, int>> uses;  // {lo, hi} -> (uses, forward uses)
  std::map<int, int> parent;
  const auto find = [&parent](int v) {
    while (parent.at(v) != v) v = parent.at(v);
    return v;
  };
  for (const auto& t : triangles) {
    for (const int v : t) parent.emplace(v, v);
  }
  s::MeshTopologyFigures f;
  for (const auto& t : triangles) {
    for (int i = 0; i < 3; ++i) {
      const int from = t[i], to = t[(i + 1) % 3];
      auto& use = uses[std::minmax(from, to)];
      ++use.first;
      use.second += from < to;
      parent.at(find(from)) = find(to);
    }
  }
  f.triangles = triangles.size();
  f.vertices = parent.size();
  for (const auto& [v, p] : parent) f.components += find(v) == v;
  f.edges = uses.size();
  for (const auto& [edge, use] : uses) {
    f.boundary_edges += use.first == 1;
    f.non_manifold_edges += use.first > 2;
    f.misoriented_edges += use.first >= 2 && 2 * use.second != use.first;
  }
  return f;
}

void expect_counts_as_brute_force(const s::MeshTopologyFigures& f, const std::vector<std::array<int, 3>>& triangles) {
  const s::MeshTopologyFigures expected = brute_force_counts(triangles);
  EXPECT_EQ(f.vertices, expected.vertices);
  EXPECT_EQ(f.edges, expected.edges);
  EXPECT_EQ(f.triangles, expected.triangles);
  EXPECT_EQ(f.components, expected.components);
  EXPECT_EQ(f.boundary_edges, expected.boundary_edges);
  EXPECT_EQ(f.non_manifold_edges, expected.non_manifold_edges);
  EXPECT_EQ(f.misoriented_edges, expected.misoriented_edges);
}

// Moves `count` random vertices by up to `amplitude` in each coordinate.
void perturb(s::SurfaceMesh& mesh, std::mt19937& random, int count, double amplitude) {
  std::uniform_int_distribution<std::size_t> vertex(0, mesh.vertices.size() - 1);
  std::uniform_real_distribution<double> shift(-amplitude, amplitude);
  for (int k = 0; k < count; ++k) mesh.vertices[vertex(random)] += Vec3(shift(random), shift(random), shift(random));
}

}  // namespace

TEST(SelfIntersection, EdgeNeighboursFoldedOntoEachOther) {
  s::SurfaceMesh mesh;
  mesh.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0.3, 0.4, 0)};
  mesh.triangles = {{0, 1, 2}, {1, 0, 3}};  // an oriented manifold with a boundary
  expect_self_intersection(mesh, true);      // coplanar, both apexes on one side of the edge
  mesh.vertices[3] = Vec3(0.3, -0.4, 0);
  expect_self_intersection(mesh, false);  // flat
  mesh.vertices[3] = Vec3(0.3, 0.4, 1e-9);
  expect_self_intersection(mesh, false);  // nearly folded, but they meet in the edge only
}

TEST(SelfIntersection, VertexNeighboursCrossing) {
  // A fan around vertex 0 (a manifold vertex), whose first and last triangles share vertex 0
  // only; the last one's far edge runs through the first one, or stops short of it.
  s::SurfaceMesh mesh;
  mesh.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0.2, 0.2, -1), Vec3(0.2, 0.2, 1)};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}};
  EXPECT_TRUE(s::mesh_topology(mesh.triangles).vertex_manifold);
  expect_self_intersection(mesh, true);
  mesh.vertices[4] = Vec3(0.2, 0.2, -0.5);
  expect_self_intersection(mesh, false);
}

TEST(SelfIntersection, VertexNeighboursCrossingInAClosedStar) {
  // The fan above closed into an umbrella around vertex 0: its last-but-one triangle's far edge
  // runs through the first one, which shares only vertex 0 with it. Then the same umbrella
  // flat, and lifted a little off the plane: nothing crosses.
  s::SurfaceMesh mesh;
  mesh.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0.2, 0.2, -1), Vec3(0.2, 0.2, 1)};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}};
  expect_self_intersection(mesh, true);
  mesh.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(-1, 0, 0), Vec3(0, -1, 0)};
  expect_self_intersection(mesh, false);
  for (std::size_t v = 1; v < mesh.vertices.size(); ++v) mesh.vertices[v].z() = 0.1 * static_cast<double>(v);
  expect_self_intersection(mesh, false);
}

TEST(SelfIntersection, TrianglePiercingTheSphereFarAway) {
  s::SurfaceMesh mesh;
  append(mesh, icosphere(4), 0);
  expect_self_intersection(mesh, false);
  s::SurfaceMesh needle;
  needle.vertices = {Vec3(0.1, 0.2, 0.9), Vec3(0.11, 0.2, 1.1), Vec3(0.09, 0.2, 1.1)};
  needle.triangles = {{0, 1, 2}};
  append(mesh, needle, 0);
  expect_self_intersection(mesh, true);
  for (std::size_t v = mesh.vertices.size() - 3; v < mesh.vertices.size(); ++v) mesh.vertices[v] += Vec3(0, 0, 0.2);
  expect_self_intersection(mesh, false);  // just outside

  // One vertex pulled through the centre to the other side: its triangles cross far ones.
  s::SurfaceMesh pulled = icosphere(3);
  pulled.vertices[7] *= -1.5;
  expect_self_intersection(pulled, true);
}

TEST(SelfIntersection, DegenerateTriangleInAManifold) {
  s::SurfaceMesh mesh;
  append(mesh, tetrahedron(), 0);
  s::SurfaceMesh flat;
  flat.vertices = {Vec3(5, 0, 0), Vec3(6, 0, 0), Vec3(7, 0, 0)};
  flat.triangles = {{0, 1, 2}};
  append(mesh, flat, 0);
  EXPECT_TRUE(s::mesh_topology(mesh.triangles).vertex_manifold);
  expect_self_intersection(mesh, true);
}

TEST(SelfIntersection, TouchingShells) {
  // Two unit cubes face to face, each its own shell with its own vertices: the faces overlap.
  s::SurfaceMesh cubes;
  append(cubes, cube(1.0), 0);
  append(cubes, translated(cube(1.0), Vec3(1, 0, 0)), 1);
  expect_closed_manifold(s::surface_quality(cubes).topology);
  expect_self_intersection(cubes, true);
  s::SurfaceMesh apart;
  append(apart, cube(1.0), 0);
  append(apart, translated(cube(1.0), Vec3(1.001, 0, 0)), 1);
  expect_self_intersection(apart, false);

  // Two tetrahedra as two shells sharing vertex 0: each shell alone is a closed manifold, the
  // whole mesh is not, and the split at the vertex counts as touching.
  s::SurfaceMesh mesh = tetrahedron();
  mesh.triangle_shell.assign(4, 0);
  mesh.vertices.insert(mesh.vertices.end(), {Vec3(-1, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, -1)});
  for (auto t : reversed(tetrahedron()).triangles) {
    for (int& v : t) v = v == 0 ? 0 : v + 3;
    mesh.triangles.push_back(t);
    mesh.triangle_shell.push_back(1);
  }
  const s::SurfaceQuality q = s::surface_quality(mesh);
  for (const s::ShellQuality& shell : q.shells) {
    expect_counts(shell.topology, 4, 6, 4, 2);
    expect_closed_manifold(shell.topology);
    EXPECT_EQ(shell.topology.genus, 0);
  }
  expect_counts(q.topology, 7, 12, 8, 3);
  EXPECT_EQ(q.topology.non_manifold_vertices, 1u);
  EXPECT_FALSE(q.topology.genus.has_value());
  expect_self_intersection(mesh, true);
}

TEST(SelfIntersection, PerturbedSpheresMatchTheSurfaceMeshPath) {
  std::mt19937 random(12345);
  int intersecting = 0, clean = 0;
  for (int trial = 0; trial < 60; ++trial) {
    s::SurfaceMesh mesh;
    append(mesh, icosphere(2 + trial % 2), 0);
    perturb(mesh, random, 1 + trial % 5, 0.02 * (1 + trial % 8) * (1 + trial % 8));
    if (trial % 7 == 0) {  // a small cavity, inside the sphere or crossing it
      append(mesh, translated(scaled(reversed(icosphere(1)), 0.3), Vec3(trial % 2 ? 0.9 : 0.2, 0, 0)), 1);
    }
    const bool expected = s::self_intersects_through_surface_mesh(mesh);
    EXPECT_EQ(s::self_intersects(mesh), expected) << "trial " << trial;
    EXPECT_EQ(s::self_intersects(mesh, s::surface_quality(mesh)), expected) << "trial " << trial;
    (expected ? intersecting : clean) += 1;
  }
  // Both answers occur, so the comparison means something.
  EXPECT_GT(intersecting, 5);
  EXPECT_GT(clean, 5);
}

TEST(SurfaceQuality, RandomSoupsMatchBruteForceCounts) {
  // Few vertices for many triangles: repeated corners, edges in many triangles, both
  // orientations, shells sharing vertices or not.
  std::mt19937 random(2024);
  for (int trial = 0; trial < 300; ++trial) {
    const int vertices = 4 + 2 * (trial % 4);
    std::uniform_int_distribution<int> vertex(0, vertices - 1), shell(0, 1 + trial % 3);
    std::uniform_real_distribution<double> coordinate(-1, 1);
    s::SurfaceMesh mesh;
    for (int v = 0; v < vertices; ++v) mesh.vertices.emplace_back(coordinate(random), coordinate(random), coordinate(random));
    for (int t = 0; t < 1 + trial % 12; ++t) {
      const int own = shell(random);
      mesh.triangle_shell.push_back(own);
      // Odd trials: shell 0 on even vertices, the others on odd ones, so they rarely touch.
      const auto corner = [&] { return trial % 2 ? std::min(vertex(random) / 2 * 2 + (own > 0), vertices - 1) : vertex(random); };
      mesh.triangles.push_back({corner(), corner(), corner()});
    }
    const s::SurfaceQuality q = s::surface_quality(mesh);
    expect_counts_as_brute_force(q.topology, mesh.triangles);
    for (std::size_t sh = 0; sh < q.shells.size(); ++sh) {
      std::vector<std::array<int, 3>> own;
      for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        if (mesh.triangle_shell[t] == static_cast<int>(sh)) own.push_back(mesh.triangles[t]);
      }
      expect_counts_as_brute_force(q.shells[sh].topology, own);
    }
  }
}

TEST(SurfaceQuality, OneAndTwoThreadsGiveTheSameFigures) {
  std::mt19937 random(99);
  s::SurfaceMesh mesh;
  append(mesh, icosphere(5), 0);
  append(mesh, translated(reversed(icosphere(3)), Vec3(0.2, 0, 0)), 1);
  append(mesh, translated(torus(3.0, 1.0, 96, 48), Vec3(6, 0, 0)), 2);
  perturb(mesh, random, 2000, 0.002);
  s::SurfaceMesh crossing = mesh;
  perturb(crossing, random, 20, 0.5);
  s::SurfaceQuality one, two;
  bool one_intersects = false, two_intersects = true, one_crossing = false, two_crossing = true;
  {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = s::surface_quality(mesh);
    one_intersects = s::self_intersects(mesh);
    one_crossing = s::self_intersects(crossing);
  }
  {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = s::surface_quality(mesh);
    two_intersects = s::self_intersects(mesh);
    two_crossing = s::self_intersects(crossing);
  }
  expect_same_quality(one, two);
  EXPECT_EQ(one_intersects, two_intersects);
  EXPECT_EQ(one_intersects, s::self_intersects_through_surface_mesh(mesh));
  EXPECT_EQ(one_crossing, two_crossing);
  EXPECT_EQ(one_crossing, s::self_intersects_through_surface_mesh(crossing));
}
