// Surface mesh quality: combinatorics from sorted edge uses and per-vertex links, geometry from
// one pass over the triangles, self-intersection through CGAL's Polygon_mesh_processing.
#include "skinmesh/surface/surface_quality.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

namespace skinmesh::surface {

namespace {

using Triangle = std::array<int, 3>;

constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Combinatorics

// Union-find over integer ids, for connected pieces and vertex links.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];  // path halving
    return i;
  }
  void unite(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

 private:
  std::vector<std::size_t> parent_;
};

// One use of an undirected edge {lo, hi} by a triangle; forward when the triangle runs lo -> hi.
struct EdgeUse {
  int lo, hi;
  bool forward;
  bool operator<(const EdgeUse& o) const { return lo != o.lo ? lo < o.lo : hi < o.hi; }
  bool same_edge(const EdgeUse& o) const { return lo == o.lo && hi == o.hi; }
};

std::vector<EdgeUse> sorted_edge_uses(const std::vector<Triangle>& triangles) {
  std::vector<EdgeUse> uses;
  uses.reserve(3 * triangles.size());
  for (const Triangle& t : triangles) {
    for (int i = 0; i < 3; ++i) {
      const int from = t[i], to = t[(i + 1) % 3];
      uses.push_back({std::min(from, to), std::max(from, to), from < to});
    }
  }
  std::sort(uses.begin(), uses.end());
  return uses;
}

// Counts edges and classifies each by how many triangles use it, and in which directions.
void count_edges(const std::vector<Triangle>& triangles, MeshTopologyFigures& figures) {
  const std::vector<EdgeUse> uses = sorted_edge_uses(triangles);
  for (std::size_t begin = 0; begin < uses.size();) {
    std::size_t end = begin;
    std::size_t forward = 0;
    for (; end < uses.size() && uses[end].same_edge(uses[begin]); ++end) forward += uses[end].forward;
    const std::size_t count = end - begin;
    ++figures.edges;
    if (count == 1) ++figures.boundary_edges;
    if (count > 2) ++figures.non_manifold_edges;
    if (count >= 2 && 2 * forward != count) ++figures.misoriented_edges;
    begin = end;
  }
}

std::size_t index_bound(const std::vector<Triangle>& triangles) {
  int largest = -1;
  for (const Triangle& t : triangles) largest = std::max({largest, t[0], t[1], t[2]});
  return static_cast<std::size_t>(largest + 1);
}

// Distinct vertices and connected pieces (triangles sharing a vertex belong to one piece).
void count_vertices_and_pieces(const std::vector<Triangle>& triangles, MeshTopologyFigures& figures) {
  const std::size_t n = index_bound(triangles);
  std::vector<bool> used(n, false);
  DisjointSets pieces(n);
  for (const Triangle& t : triangles) {
    for (const int v : t) used[v] = true;
    pieces.unite(t[0], t[1]);
    pieces.unite(t[0], t[2]);
  }
  for (std::size_t v = 0; v < n; ++v) {
    if (!used[v]) continue;
    ++figures.vertices;
    if (pieces.find(v) == v) ++figures.components;
  }
}

// The link of a vertex: for each triangle around it, the edge opposite to it. The triangles form
// one fan (a path) or one closed umbrella (a cycle) exactly when the link is one path or cycle.
bool link_is_path_or_cycle(const std::vector<std::pair<int, int>>& link) {
  std::vector<int> ends;
  ends.reserve(2 * link.size());
  for (const auto& [a, b] : link) {
    ends.push_back(a);
    ends.push_back(b);
  }
  std::sort(ends.begin(), ends.end());
  ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
  const auto local = [&ends](int v) {
    return static_cast<std::size_t>(std::lower_bound(ends.begin(), ends.end(), v) - ends.begin());
  };
  std::vector<int> degree(ends.size(), 0);
  DisjointSets parts(ends.size());
  for (const auto& [a, b] : link) {
    ++degree[local(a)];
    ++degree[local(b)];
    parts.unite(local(a), local(b));
  }
  std::size_t roots = 0, path_ends = 0;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    if (degree[i] > 2) return false;
    if (degree[i] == 1) ++path_ends;
    if (parts.find(i) == i) ++roots;
  }
  return roots == 1 && (path_ends == 0 || path_ends == 2);
}

void count_non_manifold_vertices(const std::vector<Triangle>& triangles, MeshTopologyFigures& figures) {
  // Incident triangles per vertex, as compressed rows (counting sort by vertex).
  const std::size_t n = index_bound(triangles);
  std::vector<std::size_t> row(n + 1, 0);
  for (const Triangle& t : triangles) {
    for (const int v : t) ++row[v + 1];
  }
  std::partial_sum(row.begin(), row.end(), row.begin());
  std::vector<std::pair<int, int>> opposite(row[n]);
  std::vector<std::size_t> fill(row.begin(), row.end() - 1);
  for (const Triangle& t : triangles) {
    for (int i = 0; i < 3; ++i) opposite[fill[t[i]]++] = {t[(i + 1) % 3], t[(i + 2) % 3]};
  }
  std::vector<std::pair<int, int>> link;
  for (std::size_t v = 0; v < n; ++v) {
    if (row[v] == row[v + 1]) continue;
    link.assign(opposite.begin() + row[v], opposite.begin() + row[v + 1]);
    if (!link_is_path_or_cycle(link)) ++figures.non_manifold_vertices;
  }
}

void set_flags_and_genus(MeshTopologyFigures& f) {
  f.euler_characteristic = static_cast<int>(f.vertices) - static_cast<int>(f.edges) +
                           static_cast<int>(f.triangles);
  // No triangles is no surface: not closed, so a shell the mesher missed cannot pass as one.
  f.closed = f.triangles > 0 && f.boundary_edges == 0;
  f.edge_manifold = f.closed && f.non_manifold_edges == 0;
  f.vertex_manifold = f.non_manifold_vertices == 0;
  f.consistently_oriented = f.misoriented_edges == 0;
  // Each closed orientable piece has chi = 2 - 2 genus; the genus is meaningless otherwise.
  const int twice_genus = 2 * static_cast<int>(f.components) - f.euler_characteristic;
  if (f.edge_manifold && f.vertex_manifold && f.consistently_oriented && twice_genus % 2 == 0) {
    f.genus = twice_genus / 2;
  }
}

// ---------------------------------------------------------------------------------------------
// Geometry

struct TriangleShape {
  std::array<double, 3> angles;  // degrees, at the three corners
  double shortest_edge, longest_edge;
  double twice_area;
};

// Angle between u and v by atan2(|u x v|, u . v): accurate also near 0 and 180 degrees.
double angle_degrees(const Vec3& u, const Vec3& v) {
  return std::atan2(u.cross(v).norm(), u.dot(v)) * kDegreesPerRadian;
}

TriangleShape triangle_shape(const Vec3& a, const Vec3& b, const Vec3& c) {
  TriangleShape shape;
  shape.angles = {angle_degrees(b - a, c - a), angle_degrees(c - b, a - b), angle_degrees(a - c, b - c)};
  const double ab = (b - a).norm(), bc = (c - b).norm(), ca = (a - c).norm();
  shape.shortest_edge = std::min({ab, bc, ca});
  shape.longest_edge = std::max({ab, bc, ca});
  shape.twice_area = (b - a).cross(c - a).norm();
  return shape;
}

// Sums over all triangles that become the angle and size figures.
struct AngleTally {
  double min_angle = std::numeric_limits<double>::infinity();
  double max_angle = -std::numeric_limits<double>::infinity();
  double sum_min_angles = 0.0;
  std::size_t below_20 = 0, below_30 = 0;
};

void add_shape(const TriangleShape& shape, AngleTally& tally, SurfaceQuality& q) {
  const double smallest = *std::min_element(shape.angles.begin(), shape.angles.end());
  const double largest = *std::max_element(shape.angles.begin(), shape.angles.end());
  tally.min_angle = std::min(tally.min_angle, smallest);
  tally.max_angle = std::max(tally.max_angle, largest);
  tally.sum_min_angles += smallest;
  tally.below_20 += smallest < 20.0;
  tally.below_30 += smallest < 30.0;
  // A triangle's smallest angle is at most 60 degrees; rounding may exceed it by an ulp.
  const int bin = std::clamp(static_cast<int>(smallest / kMinAngleBinWidth), 0, kMinAngleBins - 1);
  ++q.min_angle_histogram[bin];
  const double ratio = shape.shortest_edge > 0.0 ? shape.longest_edge / shape.shortest_edge
                                                 : std::numeric_limits<double>::infinity();
  q.max_edge_ratio = std::max(q.max_edge_ratio, ratio);
  if (shape.twice_area == 0.0) ++q.degenerate_triangles;
}

void finish_angles(const AngleTally& tally, std::size_t triangles, SurfaceQuality& q) {
  if (triangles == 0) return;
  const double n = static_cast<double>(triangles);
  q.min_angle = tally.min_angle;
  q.max_angle = tally.max_angle;
  q.mean_min_angle = tally.sum_min_angles / n;
  q.percent_min_angle_below_20 = 100.0 * static_cast<double>(tally.below_20) / n;
  q.percent_min_angle_below_30 = 100.0 * static_cast<double>(tally.below_30) / n;
}

// Signed volumes are taken relative to the centre of the vertices' bounding box: the result of
// a closed shell does not depend on the origin, but a nearby one keeps the products small and
// the rounding low for molecules far from the coordinate origin.
Vec3 volume_origin(const std::vector<Vec3>& vertices) {
  if (vertices.empty()) return Vec3::Zero();
  Vec3 low = vertices.front(), high = vertices.front();
  for (const Vec3& p : vertices) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  return 0.5 * (low + high);
}

// ---------------------------------------------------------------------------------------------

int triangle_shell(const SurfaceMesh& mesh, std::size_t t) {
  return mesh.triangle_shell.empty() ? 0 : mesh.triangle_shell[t];
}

void check_mesh(const SurfaceMesh& mesh) {
  if (!mesh.triangle_shell.empty() && mesh.triangle_shell.size() != mesh.triangles.size()) {
    throw std::invalid_argument("surface_quality: triangle_shell has " +
                                std::to_string(mesh.triangle_shell.size()) + " entries for " +
                                std::to_string(mesh.triangles.size()) + " triangles");
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (triangle_shell(mesh, t) < 0) {
      throw std::invalid_argument("surface_quality: triangle " + std::to_string(t) +
                                  " has a negative shell index");
    }
    for (const int v : mesh.triangles[t]) {
      if (v < 0 || static_cast<std::size_t>(v) >= mesh.vertices.size()) {
        throw std::invalid_argument("surface_quality: triangle " + std::to_string(t) +
                                    " has vertex index " + std::to_string(v) + " out of range");
      }
    }
  }
}

std::size_t shell_count(const SurfaceMesh& mesh) {
  std::size_t count = mesh.shells.size();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    count = std::max(count, static_cast<std::size_t>(triangle_shell(mesh, t)) + 1);
  }
  return count;
}

void add_shell_topology(const SurfaceMesh& mesh, SurfaceQuality& q) {
  std::vector<std::vector<Triangle>> by_shell(q.shells.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    by_shell[triangle_shell(mesh, t)].push_back(mesh.triangles[t]);
  }
  for (std::size_t s = 0; s < q.shells.size(); ++s) q.shells[s].topology = mesh_topology(by_shell[s]);
}

void add_geometry(const SurfaceMesh& mesh, SurfaceQuality& q) {
  const Vec3 origin = volume_origin(mesh.vertices);
  AngleTally tally;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& tri = mesh.triangles[t];
    const Vec3 a = mesh.vertices[tri[0]] - origin;
    const Vec3 b = mesh.vertices[tri[1]] - origin;
    const Vec3 c = mesh.vertices[tri[2]] - origin;
    const TriangleShape shape = triangle_shape(a, b, c);
    add_shape(shape, tally, q);
    ShellQuality& shell = q.shells[triangle_shell(mesh, t)];
    shell.area += 0.5 * shape.twice_area;
    shell.volume += a.dot(b.cross(c)) / 6.0;  // divergence theorem: the cone from the origin
  }
  finish_angles(tally, mesh.triangles.size(), q);
  for (const ShellQuality& shell : q.shells) {
    q.area += shell.area;
    q.volume += shell.volume;
  }
}

std::size_t count_unused_vertices(const SurfaceMesh& mesh) {
  std::vector<bool> used(mesh.vertices.size(), false);
  for (const Triangle& t : mesh.triangles) {
    for (const int v : t) used[v] = true;
  }
  return static_cast<std::size_t>(std::count(used.begin(), used.end(), false));
}

// ---------------------------------------------------------------------------------------------
// Self-intersection

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using CgalMesh = CGAL::Surface_mesh<Point>;

bool has_repeated_corner(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

// The mesh as a CGAL Surface_mesh with the same vertices and faces; false when a face cannot be
// added because the triangles are not an oriented manifold around some vertex or edge.
bool build_manifold_mesh(const SurfaceMesh& mesh, CgalMesh& out) {
  std::vector<CgalMesh::Vertex_index> ids;
  ids.reserve(mesh.vertices.size());
  for (const Vec3& p : mesh.vertices) ids.push_back(out.add_vertex(Point(p.x(), p.y(), p.z())));
  for (const Triangle& t : mesh.triangles) {
    if (out.add_face(ids[t[0]], ids[t[1]], ids[t[2]]) == CgalMesh::null_face()) return false;
  }
  return true;
}

// The triangles as a polygon soup made into a Surface_mesh: orient_polygon_soup duplicates
// the vertices and edges where the triangles are not a manifold.
CgalMesh build_split_mesh(const SurfaceMesh& mesh) {
  std::vector<Point> points;
  points.reserve(mesh.vertices.size());
  for (const Vec3& p : mesh.vertices) points.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::array<std::size_t, 3>> polygons;
  polygons.reserve(mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    polygons.push_back({static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                        static_cast<std::size_t>(t[2])});
  }
  CGAL::Polygon_mesh_processing::orient_polygon_soup(points, polygons);
  CgalMesh out;
  CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, polygons, out);
  return out;
}

}  // namespace

MeshTopologyFigures mesh_topology(const std::vector<std::array<int, 3>>& triangles) {
  for (const Triangle& t : triangles) {
    if (std::min({t[0], t[1], t[2]}) < 0) throw std::invalid_argument("mesh_topology: negative vertex index");
  }
  MeshTopologyFigures figures;
  figures.triangles = triangles.size();
  count_edges(triangles, figures);
  count_vertices_and_pieces(triangles, figures);
  count_non_manifold_vertices(triangles, figures);
  set_flags_and_genus(figures);
  return figures;
}

SurfaceQuality surface_quality(const SurfaceMesh& mesh) {
  check_mesh(mesh);
  SurfaceQuality q;
  q.vertices = mesh.vertices.size();
  q.unused_vertices = count_unused_vertices(mesh);
  q.shells.resize(shell_count(mesh));
  for (std::size_t s = 0; s < q.shells.size(); ++s) q.shells[s].shell = static_cast<int>(s);
  add_shell_topology(mesh, q);
  q.topology = mesh_topology(mesh.triangles);
  add_geometry(mesh, q);
  return q;
}

bool self_intersects(const SurfaceMesh& mesh) {
  check_mesh(mesh);
  if (std::any_of(mesh.triangles.begin(), mesh.triangles.end(), has_repeated_corner)) return true;
  CgalMesh cgal_mesh;
  if (!build_manifold_mesh(mesh, cgal_mesh)) cgal_mesh = build_split_mesh(mesh);
  return CGAL::Polygon_mesh_processing::does_self_intersect(cgal_mesh);
}

}  // namespace skinmesh::surface
