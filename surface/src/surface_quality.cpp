// Surface mesh quality: combinatorics from the star of each vertex (its incident triangles), in
// parallel over the vertices; geometry from one pass over the triangles whose sums run in
// triangle order; self-intersection by spatial blocks whose candidate pairs CGAL's exact
// predicates decide, or through CGAL's Polygon_mesh_processing when the mesh is no manifold.
#include "skinmesh/surface/surface_quality.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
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

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "disjoint_sets.hpp"

namespace skinmesh::surface {

namespace {

using Triangle = std::array<int, 3>;

constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

// Runs body(begin, end) on pieces of [0, n) of about `grain` items, in parallel (TBB). Every
// caller combines the pieces' results independently of their order.
template <class Body>
void for_each_range(std::size_t n, std::size_t grain, const Body& body) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                    [&body](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
}

// ---------------------------------------------------------------------------------------------
// Combinatorics

std::size_t index_bound(const std::vector<Triangle>& triangles) {
  int largest = -1;
  for (const Triangle& t : triangles) largest = std::max({largest, t[0], t[1], t[2]});
  return static_cast<std::size_t>(largest + 1);
}

// Entries grouped by key as compressed rows: key k's entries are entries[row[k] .. row[k + 1]).
template <class Value>
struct Rows {
  std::vector<std::size_t> row;
  std::vector<Value> entries;
};

// Rows filled in two parallel passes over the items; entries_of(i, add) calls add(key, value)
// for each entry of item i. The order within a row depends on the threads: the callers only
// use what does not depend on it.
template <class Value, class EntriesOf>
Rows<Value> parallel_rows(std::size_t items, std::size_t keys, const EntriesOf& entries_of) {
  std::vector<std::atomic<std::size_t>> next(keys);  // counts, then where the next entry goes
  for_each_range(items, 1 << 14, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      entries_of(i, [&next](std::size_t key, const Value&) { next[key].fetch_add(1, std::memory_order_relaxed); });
    }
  });
  Rows<Value> rows;
  rows.row.resize(keys + 1);
  rows.row[0] = 0;
  for (std::size_t k = 0; k < keys; ++k) {
    rows.row[k + 1] = rows.row[k] + next[k].load(std::memory_order_relaxed);
    next[k].store(rows.row[k], std::memory_order_relaxed);
  }
  rows.entries.resize(rows.row[keys]);
  for_each_range(items, 1 << 14, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      entries_of(i, [&](std::size_t key, const Value& value) {
        rows.entries[next[key].fetch_add(1, std::memory_order_relaxed)] = value;
      });
    }
  });
  return rows;
}

// The triangles around each vertex: for the corner at v, the other two corners in the
// triangle's order, the edge of v's link opposite to it. The triangle runs v -> first ->
// second, so it uses edge {v, first} leaving v and edge {v, second} entering v.
Rows<std::pair<int, int>> vertex_stars(const std::vector<Triangle>& triangles, std::size_t n) {
  return parallel_rows<std::pair<int, int>>(triangles.size(), n, [&triangles](std::size_t t, const auto& add) {
    const Triangle& tri = triangles[t];
    for (int i = 0; i < 3; ++i) add(tri[i], {tri[(i + 1) % 3], tri[(i + 2) % 3]});
  });
}

// What the star of one vertex v says: the edges {v, w} with w >= v (each edge is counted at its
// lower end, where all its uses show) and whether the triangles around v form one fan (the link
// is one path) or one closed umbrella (one cycle).
struct StarFigures {
  bool used = false;
  bool manifold = true;
  std::uint32_t edges = 0, boundary_edges = 0, non_manifold_edges = 0, misoriented_edges = 0;
};

// Scratch space of star_figures, kept from one vertex to the next.
struct LinkScratch {
  std::vector<int> ends, degree, leaving;
  DisjointSets parts;
};

StarFigures star_figures(int v, const std::pair<int, int>* begin, const std::pair<int, int>* end,
                         LinkScratch& s) {
  s.ends.clear();
  for (const auto* e = begin; e != end; ++e) {
    s.ends.push_back(e->first);
    s.ends.push_back(e->second);
  }
  std::sort(s.ends.begin(), s.ends.end());
  s.ends.erase(std::unique(s.ends.begin(), s.ends.end()), s.ends.end());
  const auto local = [&s](int w) {
    return static_cast<std::size_t>(std::lower_bound(s.ends.begin(), s.ends.end(), w) - s.ends.begin());
  };
  const std::size_t m = s.ends.size();
  s.degree.assign(m, 0);
  s.leaving.assign(m, 0);
  s.parts.reset(m);
  for (const auto* e = begin; e != end; ++e) {
    const std::size_t a = local(e->first), b = local(e->second);
    ++s.degree[a];
    ++s.degree[b];
    ++s.leaving[a];
    s.parts.unite(a, b);
  }
  StarFigures f;
  f.used = begin != end;
  std::size_t roots = 0, path_ends = 0;
  for (std::size_t i = 0; i < m; ++i) {
    if (s.degree[i] > 2) f.manifold = false;
    if (s.degree[i] == 1) ++path_ends;
    if (s.parts.find(i) == i) ++roots;
    const int w = s.ends[i];
    if (w < v) continue;
    // Edge {v, w} is used by the triangles leaving v towards w (forward, v being the lower end)
    // and those entering v from w. A triangle with a repeated corner v has a self-edge {v, v}
    // whose every use shows once leaving and once entering, and never runs forward.
    const int uses = w == v ? s.leaving[i] : s.degree[i];
    const int forward = w == v ? 0 : s.leaving[i];
    ++f.edges;
    if (uses == 1) ++f.boundary_edges;
    if (uses > 2) ++f.non_manifold_edges;
    if (uses >= 2 && 2 * forward != uses) ++f.misoriented_edges;
  }
  f.manifold = f.manifold && roots == 1 && (path_ends == 0 || path_ends == 2);
  return f;
}

// The figures of every vertex's star, in parallel; the stars are dropped when done.
std::vector<StarFigures> all_star_figures(const std::vector<Triangle>& triangles, std::size_t n) {
  const Rows<std::pair<int, int>> stars = vertex_stars(triangles, n);
  std::vector<StarFigures> star(n);
  for_each_range(n, 4096, [&](std::size_t first, std::size_t last) {
    LinkScratch scratch;
    for (std::size_t v = first; v < last; ++v) {
      star[v] = star_figures(static_cast<int>(v), stars.entries.data() + stars.row[v],
                             stars.entries.data() + stars.row[v + 1], scratch);
    }
  });
  return star;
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

// No edge in three or more triangles, none misoriented, and the triangles around each vertex
// one fan or one umbrella.
bool oriented_manifold(const std::vector<Triangle>& triangles) {
  const std::vector<StarFigures> star = all_star_figures(triangles, index_bound(triangles));
  return std::all_of(star.begin(), star.end(), [](const StarFigures& s) {
    return s.manifold && s.non_manifold_edges == 0 && s.misoriented_edges == 0;
  });
}

// Adds the counts of one part to those of the whole (flags and genus are set afterwards).
void add_counts(const MeshTopologyFigures& part, MeshTopologyFigures& whole) {
  whole.vertices += part.vertices;
  whole.edges += part.edges;
  whole.triangles += part.triangles;
  whole.components += part.components;
  whole.boundary_edges += part.boundary_edges;
  whole.non_manifold_edges += part.non_manifold_edges;
  whole.non_manifold_vertices += part.non_manifold_vertices;
  whole.misoriented_edges += part.misoriented_edges;
}

// Topology figures of the triangles per group of vertices, group[v] in [0, groups); all vertices
// are in group 0 when group is empty. The three corners of a triangle must be in one group: then
// every vertex, edge and connected piece is in one group, and a group's figures are those of its
// triangles alone.
std::vector<MeshTopologyFigures> grouped_topology(const std::vector<Triangle>& triangles,
                                                  const std::vector<int>& group, std::size_t groups) {
  const auto group_of = [&group](std::size_t v) { return group.empty() ? 0 : group[v]; };
  const std::size_t n = index_bound(triangles);
  const std::vector<StarFigures> star = all_star_figures(triangles, n);
  DisjointSets pieces(n);
  for (const Triangle& t : triangles) {
    pieces.unite(t[0], t[1]);
    pieces.unite(t[0], t[2]);
  }
  std::vector<MeshTopologyFigures> figures(groups);
  for (const Triangle& t : triangles) ++figures[group_of(t[0])].triangles;
  for (std::size_t v = 0; v < n; ++v) {
    const StarFigures& s = star[v];
    if (!s.used) continue;
    MeshTopologyFigures& f = figures[group_of(v)];
    ++f.vertices;
    if (pieces.find(v) == v) ++f.components;
    if (!s.manifold) ++f.non_manifold_vertices;
    f.edges += s.edges;
    f.boundary_edges += s.boundary_edges;
    f.non_manifold_edges += s.non_manifold_edges;
    f.misoriented_edges += s.misoriented_edges;
  }
  for (MeshTopologyFigures& f : figures) set_flags_and_genus(f);
  return figures;
}

// ---------------------------------------------------------------------------------------------
// Geometry

struct TriangleShape {
  std::array<double, 3> angles;  // degrees, at the three corners
  double shortest_edge, longest_edge;
  double twice_area;
  double cone_volume;  // signed volume of the cone from the volume origin
};

// Angle between u and v by atan2(|u x v|, u . v): accurate also near 0 and 180 degrees.
double angle_degrees(const Vec3& u, const Vec3& v) {
  return std::atan2(u.cross(v).norm(), u.dot(v)) * kDegreesPerRadian;
}

// The corners are relative to the volume origin.
TriangleShape triangle_shape(const Vec3& a, const Vec3& b, const Vec3& c) {
  TriangleShape shape;
  shape.angles = {angle_degrees(b - a, c - a), angle_degrees(c - b, a - b), angle_degrees(a - c, b - c)};
  const double ab = (b - a).norm(), bc = (c - b).norm(), ca = (a - c).norm();
  shape.shortest_edge = std::min({ab, bc, ca});
  shape.longest_edge = std::max({ab, bc, ca});
  shape.twice_area = (b - a).cross(c - a).norm();
  shape.cone_volume = a.dot(b.cross(c)) / 6.0;  // divergence theorem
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

// The shell of each vertex (-1 when unused), or nothing when a vertex is in two shells.
std::vector<int> vertex_shells(const SurfaceMesh& mesh) {
  std::vector<int> shell(mesh.vertices.size(), -1);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (const int v : mesh.triangles[t]) {
      if (shell[v] >= 0 && shell[v] != triangle_shell(mesh, t)) return {};
      shell[v] = triangle_shell(mesh, t);
    }
  }
  return shell;
}

// Shells that share no vertex are the groups of one pass over all triangles, and the whole
// mesh is their sum; shells that touch need a pass each and one over all triangles.
void add_topology(const SurfaceMesh& mesh, SurfaceQuality& q) {
  const std::vector<int> shell_of = vertex_shells(mesh);
  if (shell_of.empty()) {
    std::vector<std::vector<Triangle>> by_shell(q.shells.size());
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      by_shell[triangle_shell(mesh, t)].push_back(mesh.triangles[t]);
    }
    for (std::size_t s = 0; s < q.shells.size(); ++s) q.shells[s].topology = mesh_topology(by_shell[s]);
    q.topology = mesh_topology(mesh.triangles);
    return;
  }
  const std::vector<MeshTopologyFigures> figures = grouped_topology(mesh.triangles, shell_of, q.shells.size());
  for (std::size_t s = 0; s < q.shells.size(); ++s) {
    q.shells[s].topology = figures[s];
    add_counts(figures[s], q.topology);
  }
  set_flags_and_genus(q.topology);
}

// The shapes are computed in parallel, a batch at a time; the sums run in triangle order, so
// they are those of one sequential pass whatever the number of threads.
void add_geometry(const SurfaceMesh& mesh, SurfaceQuality& q) {
  constexpr std::size_t kBatch = std::size_t{1} << 18;
  const Vec3 origin = volume_origin(mesh.vertices);
  AngleTally tally;
  std::vector<TriangleShape> shapes;
  for (std::size_t first = 0; first < mesh.triangles.size(); first += kBatch) {
    shapes.resize(std::min(kBatch, mesh.triangles.size() - first));
    for_each_range(shapes.size(), 2048, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        const Triangle& tri = mesh.triangles[first + i];
        shapes[i] = triangle_shape(mesh.vertices[tri[0]] - origin, mesh.vertices[tri[1]] - origin,
                                   mesh.vertices[tri[2]] - origin);
      }
    });
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      add_shape(shapes[i], tally, q);
      ShellQuality& shell = q.shells[triangle_shell(mesh, first + i)];
      shell.area += 0.5 * shapes[i].twice_area;
      shell.volume += shapes[i].cone_volume;
    }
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

// The whole test through CGAL's Surface_mesh (after the repeated-corner check).
bool surface_mesh_self_intersects(const SurfaceMesh& mesh) {
  CgalMesh cgal_mesh;
  if (!build_manifold_mesh(mesh, cgal_mesh)) cgal_mesh = build_split_mesh(mesh);
  return CGAL::Polygon_mesh_processing::does_self_intersect(cgal_mesh);
}

Point point(const SurfaceMesh& mesh, int v) {
  const Vec3& p = mesh.vertices[v];
  return Point(p.x(), p.y(), p.z());
}

// Whether two distinct non-degenerate triangles of an oriented manifold intersect other than in
// what they share, decided as CGAL's does_self_intersect decides two faces of a Surface_mesh;
// in an oriented manifold, triangles with two corners in common are the two faces of that edge.
bool triangles_intersect(const SurfaceMesh& mesh, const Triangle& f, const Triangle& g) {
  const std::array<Point, 3> p = {point(mesh, f[0]), point(mesh, f[1]), point(mesh, f[2])};
  const std::array<Point, 3> q = {point(mesh, g[0]), point(mesh, g[1]), point(mesh, g[2])};
  std::array<int, 3> in_g{};  // where f's corner is in g, or -1
  int shared = 0;
  for (int i = 0; i < 3; ++i) {
    in_g[i] = static_cast<int>(std::find(g.begin(), g.end(), f[i]) - g.begin());
    if (in_g[i] == 3) in_g[i] = -1;
    shared += in_g[i] >= 0;
  }
  if (shared >= 2) {
    // Sharing an edge (the first of f's; when all corners are shared, every edge gives the same
    // answer), they intersect only when coplanar and folded onto each other: both apexes on the
    // same side of the edge.
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      if (in_g[i] < 0 || in_g[j] < 0) continue;
      const Point& apex_f = p[(i + 2) % 3];
      const Point& apex_g = q[3 - in_g[i] - in_g[j]];
      return CGAL::coplanar(p[i], p[j], apex_f, apex_g) &&
             CGAL::coplanar_orientation(p[i], p[j], apex_f, apex_g) == CGAL::POSITIVE;
    }
  }
  const Kernel::Triangle_3 tf(p[0], p[1], p[2]), tg(q[0], q[1], q[2]);
  if (shared == 1) {
    // Sharing one corner, they intersect when the edge of one opposite to it meets the other.
    const int i = static_cast<int>(std::find_if(in_g.begin(), in_g.end(), [](int k) { return k >= 0; }) -
                                   in_g.begin());
    const int j = in_g[i];
    const Kernel::Segment_3 sf(p[(i + 1) % 3], p[(i + 2) % 3]), sg(q[(j + 1) % 3], q[(j + 2) % 3]);
    return CGAL::do_intersect(tf, sg) || CGAL::do_intersect(tg, sf);
  }
  return CGAL::do_intersect(tf, tg);
}

bool any_collinear_triangle(const SurfaceMesh& mesh) {
  std::atomic<bool> found{false};
  for_each_range(mesh.triangles.size(), 1 << 14, [&](std::size_t begin, std::size_t end) {
    for (std::size_t t = begin; t < end && !found.load(std::memory_order_relaxed); ++t) {
      const Triangle& tri = mesh.triangles[t];
      if (CGAL::collinear(point(mesh, tri[0]), point(mesh, tri[1]), point(mesh, tri[2]))) found = true;
    }
  });
  return found;
}

CGAL::Bbox_3 triangle_box(const SurfaceMesh& mesh, const Triangle& t) {
  return point(mesh, t[0]).bbox() + point(mesh, t[1]).bbox() + point(mesh, t[2]).bbox();
}

// A uniform grid of cubic blocks over the triangles' bounding box, a few typical triangles
// across: the sweep along x in a block pairs each box with a share of the block's boxes, so
// small blocks keep it short, and they make plenty of independent tasks.
class BlockGrid {
 public:
  explicit BlockGrid(const SurfaceMesh& mesh) {
    CGAL::Bbox_3 all;
    double extents = 0.0;
    for (const Triangle& t : mesh.triangles) {
      const CGAL::Bbox_3 box = triangle_box(mesh, t);
      all += box;
      extents += std::max({box.xmax() - box.xmin(), box.ymax() - box.ymin(), box.zmax() - box.zmin()});
    }
    const double typical = extents / static_cast<double>(std::max<std::size_t>(mesh.triangles.size(), 1));
    const double widest = std::max({all.xmax() - all.xmin(), all.ymax() - all.ymin(), all.zmax() - all.zmin()});
    // At most kMaxAcross blocks along an axis bound the block count for any triangle size.
    side_ = std::max({kTrianglesAcross * typical, widest / kMaxAcross, std::numeric_limits<double>::min()});
    for (int a = 0; a < 3; ++a) {
      low_[a] = all.min(a);
      dims_[a] = 1 + axis_block(a, all.max(a));
    }
  }
  std::size_t size() const { return static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2]; }
  // The block of the point with the given coordinates.
  std::size_t block(const std::array<double, 3>& x) const {
    return (static_cast<std::size_t>(axis_block(2, x[2])) * dims_[1] + axis_block(1, x[1])) * dims_[0] +
           axis_block(0, x[0]);
  }
  // Calls fn(block) for each block the box overlaps.
  template <class Fn>
  void for_each_block(const CGAL::Bbox_3& box, const Fn& fn) const {
    for (int k = axis_block(2, box.zmin()); k <= axis_block(2, box.zmax()); ++k) {
      for (int j = axis_block(1, box.ymin()); j <= axis_block(1, box.ymax()); ++j) {
        for (int i = axis_block(0, box.xmin()); i <= axis_block(0, box.xmax()); ++i) {
          fn((static_cast<std::size_t>(k) * dims_[1] + j) * dims_[0] + i);
        }
      }
    }
  }

 private:
  static constexpr double kTrianglesAcross = 8.0;
  static constexpr double kMaxAcross = 128.0;
  // Monotone in x, so a point inside a box is in one of the box's blocks.
  int axis_block(int a, double x) const {
    const double cell = std::floor((x - low_[a]) / side_);
    return cell > 0.0 ? static_cast<int>(std::min(cell, kMaxAcross)) : 0;  // NaN to block 0
  }
  std::array<double, 3> low_{};
  std::array<int, 3> dims_{};
  double side_ = 1.0;
};

// The triangles of each block: those whose bounding box overlaps it.
Rows<int> block_rows(const SurfaceMesh& mesh, const BlockGrid& grid) {
  return parallel_rows<int>(mesh.triangles.size(), grid.size(), [&](std::size_t t, const auto& add) {
    grid.for_each_block(triangle_box(mesh, mesh.triangles[t]), [&](std::size_t b) { add(b, static_cast<int>(t)); });
  });
}

struct BlockBox {
  CGAL::Bbox_3 box;
  int triangle;
};

// Whether the star of v (its triangles' other corners, in their order) is one closed umbrella
// that projects one to one onto a coordinate plane: every triangle keeps its orientation there
// and their angles at v add up to one turn. Then two of its triangles that share only v meet
// nowhere else, for their images do not. Dropping a coordinate is exact, so exact 2D
// orientations decide it; the axis (the one the star's normal points along most) is only a choice.
bool star_projects_one_to_one(const SurfaceMesh& mesh, int v, const std::pair<int, int>* begin,
                              const std::pair<int, int>* end) {
  const std::ptrdiff_t k = end - begin;
  if (k < 3) return false;
  // One closed umbrella: following each triangle's second corner to the triangle whose first
  // corner it is goes round all k of them.
  std::ptrdiff_t at = 0;
  for (std::ptrdiff_t step = 1; step <= k; ++step) {
    std::ptrdiff_t next = -1;
    for (std::ptrdiff_t i = 0; i < k; ++i) {
      if (begin[i].first != begin[at].second) continue;
      if (next >= 0) return false;
      next = i;
    }
    if (next < 0 || (next == 0) != (step == k)) return false;
    at = next;
  }
  const Vec3& c = mesh.vertices[v];
  Vec3 normal = Vec3::Zero();
  for (const auto* t = begin; t != end; ++t) normal += (mesh.vertices[t->first] - c).cross(mesh.vertices[t->second] - c);
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(normal[a]) > std::abs(normal[axis])) axis = a;
  if (!(normal[axis] != 0.0)) return false;
  const int u = (axis + 1) % 3, w = (axis + 2) % 3;
  const auto projected = [&](int i) { return Kernel::Point_2(mesh.vertices[i][u], mesh.vertices[i][w]); };
  const CGAL::Sign side = normal[axis] > 0.0 ? CGAL::POSITIVE : CGAL::NEGATIVE;
  const Kernel::Point_2 pv = projected(v), start = projected(begin->first);
  // turn(p, q) > 0: q lies counterclockwise of p seen from v, as the star's normal sees it.
  const auto turn = [&](const Kernel::Point_2& p, const Kernel::Point_2& q) { return CGAL::orientation(pv, p, q) * side; };
  int covering = 0;  // triangles whose half-open angle [first, second) at v holds the first corner's direction
  for (const auto* t = begin; t != end; ++t) {
    const Kernel::Point_2 a = projected(t->first), b = projected(t->second);
    if (turn(a, b) != CGAL::POSITIVE) return false;
    if (turn(a, start) != CGAL::NEGATIVE && turn(start, b) == CGAL::POSITIVE) ++covering;
  }
  return covering == 1;
}

// star_projects_one_to_one for every vertex, in parallel.
std::vector<char> stars_projecting_one_to_one(const SurfaceMesh& mesh) {
  const Rows<std::pair<int, int>> stars = vertex_stars(mesh.triangles, mesh.vertices.size());
  std::vector<char> one_to_one(mesh.vertices.size(), 0);
  for_each_range(mesh.vertices.size(), 1 << 12, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      const std::pair<int, int>* row = stars.entries.data();
      one_to_one[v] = star_projects_one_to_one(mesh, static_cast<int>(v), row + stars.row[v], row + stars.row[v + 1]);
    }
  });
  return one_to_one;
}

// Whether f and g share exactly one corner and its star projects one to one: then they do not
// intersect.
bool apart_in_a_flat_star(const Triangle& f, const Triangle& g, const std::vector<char>& one_to_one) {
  int shared = -1;
  for (int a : f)
    for (int b : g)
      if (a == b) {
        if (shared >= 0) return false;
        shared = a;
      }
  return shared >= 0 && one_to_one[static_cast<std::size_t>(shared)] != 0;
}

// Whether two triangles of block b intersect. Sorted by their lowest x, each box is paired
// with those starting before it ends along x, and the pair is decided only in the block
// holding the lowest corner of the boxes' overlap, so in exactly one block.
bool block_intersects(const SurfaceMesh& mesh, const BlockGrid& grid, const Rows<int>& rows, std::size_t b,
                      const std::vector<char>& one_to_one, const std::atomic<bool>& found,
                      std::vector<BlockBox>& boxes) {
  boxes.clear();
  for (std::size_t k = rows.row[b]; k < rows.row[b + 1]; ++k) {
    boxes.push_back({triangle_box(mesh, mesh.triangles[rows.entries[k]]), rows.entries[k]});
  }
  std::sort(boxes.begin(), boxes.end(), [](const BlockBox& x, const BlockBox& y) { return x.box.xmin() < y.box.xmin(); });
  for (std::size_t i = 0; i < boxes.size() && !found.load(std::memory_order_relaxed); ++i) {
    const CGAL::Bbox_3& x = boxes[i].box;
    for (std::size_t j = i + 1; j < boxes.size() && boxes[j].box.xmin() <= x.xmax(); ++j) {
      const CGAL::Bbox_3& y = boxes[j].box;
      if (!CGAL::do_overlap(x, y)) continue;
      const std::array<double, 3> corner = {y.xmin(), std::max(x.ymin(), y.ymin()), std::max(x.zmin(), y.zmin())};
      if (grid.block(corner) != b) continue;
      const Triangle& f = mesh.triangles[boxes[i].triangle];
      const Triangle& g = mesh.triangles[boxes[j].triangle];
      if (!apart_in_a_flat_star(f, g, one_to_one) && triangles_intersect(mesh, f, g)) return true;
    }
  }
  return false;
}

// The self-intersection test of an oriented manifold without degenerate triangles: each block
// independently, in parallel.
bool blocks_intersect(const SurfaceMesh& mesh) {
  const BlockGrid grid(mesh);
  const Rows<int> rows = block_rows(mesh, grid);
  const std::vector<char> one_to_one = stars_projecting_one_to_one(mesh);
  std::atomic<bool> found{false};
  for_each_range(grid.size(), 1, [&](std::size_t begin, std::size_t end) {
    std::vector<BlockBox> boxes;
    for (std::size_t b = begin; b < end && !found.load(); ++b) {
      if (block_intersects(mesh, grid, rows, b, one_to_one, found, boxes)) found = true;
    }
  });
  return found;
}

}  // namespace

MeshTopologyFigures mesh_topology(const std::vector<std::array<int, 3>>& triangles) {
  for (const Triangle& t : triangles) {
    if (std::min({t[0], t[1], t[2]}) < 0) throw std::invalid_argument("mesh_topology: negative vertex index");
  }
  return grouped_topology(triangles, {}, 1).front();
}

SurfaceQuality surface_quality(const SurfaceMesh& mesh) {
  check_mesh(mesh);
  SurfaceQuality q;
  q.vertices = mesh.vertices.size();
  q.unused_vertices = count_unused_vertices(mesh);
  q.shells.resize(shell_count(mesh));
  for (std::size_t s = 0; s < q.shells.size(); ++s) q.shells[s].shell = static_cast<int>(s);
  add_topology(mesh, q);
  add_geometry(mesh, q);
  return q;
}

namespace {

// self_intersects after the repeated-corner test, knowing whether the triangles are an
// oriented manifold (oriented_manifold).
bool self_intersects_knowing(const SurfaceMesh& mesh, bool is_oriented_manifold) {
  // Where a Surface_mesh would hold the triangles as they are, its faces share exactly the
  // corners the triangles share by index, and the blocks decide as CGAL would.
  if (!is_oriented_manifold) return surface_mesh_self_intersects(mesh);
  return any_collinear_triangle(mesh) || blocks_intersect(mesh);
}

}  // namespace

bool self_intersects(const SurfaceMesh& mesh) {
  check_mesh(mesh);
  if (std::any_of(mesh.triangles.begin(), mesh.triangles.end(), has_repeated_corner)) return true;
  return self_intersects_knowing(mesh, oriented_manifold(mesh.triangles));
}

bool self_intersects(const SurfaceMesh& mesh, const SurfaceQuality& quality) {
  check_mesh(mesh);
  if (std::any_of(mesh.triangles.begin(), mesh.triangles.end(), has_repeated_corner)) return true;
  // The whole mesh's counts come from the same vertex stars oriented_manifold reads.
  const MeshTopologyFigures& t = quality.topology;
  return self_intersects_knowing(mesh, t.non_manifold_vertices == 0 && t.non_manifold_edges == 0 && t.misoriented_edges == 0);
}

bool self_intersects_through_surface_mesh(const SurfaceMesh& mesh) {
  check_mesh(mesh);
  if (std::any_of(mesh.triangles.begin(), mesh.triangles.end(), has_repeated_corner)) return true;
  return surface_mesh_self_intersects(mesh);
}

}  // namespace skinmesh::surface
