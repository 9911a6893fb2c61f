#include "rub_checks.hpp"

#include <gtest/gtest.h>


#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/Skin_surface_3.h>
#include <CGAL/Skin_surface_polyhedral_items_3.h>
#include <CGAL/Skin_surface_traits_3.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/mesh_skin_surface_3.h>
#include <CGAL/subdivide_skin_surface_mesh_3.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include "skinmesh/io/read_molecule.hpp"
#include "skinmesh/volume/isolated_call.hpp"

namespace skinmesh::test {

using surface::CellId;
using surface::compute_topology;
using surface::rub_mesh;

namespace {

const std::string kMoleculeDir = std::string(SKINMESH_SHARED_DIR) + "/data/molecules/";

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Atoms load_molecule(const std::string& file) {
  const skinmesh::io::Molecule mol = skinmesh::io::read_molecule(kMoleculeDir + file);
  Atoms atoms;
  for (std::size_t i = 0; i < mol.size(); ++i) {
    atoms.add(Vec3(mol.positions[i][0], mol.positions[i][1], mol.positions[i][2]), mol.radii[i]);
  }
  return atoms;
}

Atoms ring_of_atoms(int n, double big_r, double r) {
  Atoms atoms;
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * kPi * i / n;
    atoms.add(Vec3(big_r * std::cos(phi), big_r * std::sin(phi), 0.0), r);
  }
  return atoms;
}

Atoms hollow_sphere_of_atoms(int n, double big_r, double r) {
  Atoms atoms;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double ring = std::sqrt(1.0 - z * z);
    const double phi = golden * i;
    atoms.add(big_r * Vec3(ring * std::cos(phi), ring * std::sin(phi), z), r);
  }
  return atoms;
}

namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

double angle_at(const Vec3& p, const Vec3& q, const Vec3& r) {
  const Vec3 u = q - p, v = r - p;
  return std::atan2(u.cross(v).norm(), u.dot(v));  // robust near 0 and pi, unlike acos
}

}  // namespace

Analysis analyse(const std::vector<Vec3>& vertices, const std::vector<Triangle>& triangles) {
  Analysis a;
  const std::size_t nt = triangles.size();
  std::vector<char> valid(nt, 1);
  for (std::size_t t = 0; t < nt; ++t) {
    const Triangle& tri = triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] < 0 || tri[k] >= static_cast<int>(vertices.size())) valid[t] = 0;
    }
    if (valid[t] && (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2])) valid[t] = 0;
    if (!valid[t]) ++a.degenerate_triangles;
  }

  // Directed edges sorted by undirected key: the runs give each edge's triangles.
  struct Use {
    std::uint64_t key;
    int tri;
    int corner;    // corner of the edge's start vertex in tri
    bool forward;  // start < end
  };
  std::vector<Use> uses;
  uses.reserve(3 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    if (!valid[t]) continue;
    for (int k = 0; k < 3; ++k) {
      const int u = triangles[t][k], v = triangles[t][(k + 1) % 3];
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(u, v)) << 32) |
                                static_cast<std::uint32_t>(std::max(u, v));
      uses.push_back({key, static_cast<int>(t), k, u < v});
    }
  }
  std::sort(uses.begin(), uses.end(), [](const Use& x, const Use& y) {
    return x.key != y.key ? x.key < y.key : x.tri < y.tri;
  });

  // Triangles are joined across manifold edges into components; corners (t, k) are joined
  // around each vertex through the edges at it, so a vertex whose corners end up in more than
  // one class is a pinch point (two fans meeting at one vertex).
  UnionFind tri_sets(nt), corner_sets(3 * nt);
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].key == uses[i].key) ++j;
    if (j - i != 2) {
      ++a.open_or_nonmanifold_edges;
    } else {
      const Use &x = uses[i], &y = uses[i + 1];
      if (x.forward == y.forward) ++a.misoriented_edges;
      tri_sets.unite(x.tri, y.tri);
      // The same vertex in both triangles: x's start is y's end when oriented consistently;
      // match by vertex index so misoriented pairs are handled as well.
      const int xs = triangles[x.tri][x.corner], xe = triangles[x.tri][(x.corner + 1) % 3];
      const int ys = triangles[y.tri][y.corner];
      const int y_corner_of_xs = ys == xs ? y.corner : (y.corner + 1) % 3;
      const int y_corner_of_xe = ys == xe ? y.corner : (y.corner + 1) % 3;
      corner_sets.unite(3 * x.tri + x.corner, 3 * y.tri + y_corner_of_xs);
      corner_sets.unite(3 * x.tri + (x.corner + 1) % 3, 3 * y.tri + y_corner_of_xe);
    }
    i = j;
  }

  std::vector<int> corner_class_of_vertex(vertices.size(), -1);
  std::vector<char> vertex_bad(vertices.size(), 0);
  for (std::size_t t = 0; t < nt; ++t) {
    if (!valid[t]) continue;
    for (int k = 0; k < 3; ++k) {
      const int v = triangles[t][k];
      const int cls = corner_sets.find(static_cast<int>(3 * t + k));
      if (corner_class_of_vertex[v] < 0) {
        corner_class_of_vertex[v] = cls;
      } else if (corner_class_of_vertex[v] != cls) {
        vertex_bad[v] = 1;
      }
    }
  }
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    if (corner_class_of_vertex[v] < 0) ++a.unused_vertices;
    if (vertex_bad[v]) ++a.nonmanifold_vertices;
  }

  // Components with their Euler characteristic, area and signed volume. The volume is taken
  // relative to a vertex of the component, which keeps the digits on molecules far from 0.
  std::map<int, int> component_index;
  a.component_of_triangle.assign(nt, -1);
  for (std::size_t t = 0; t < nt; ++t) {
    if (!valid[t]) continue;
    const int root = tri_sets.find(static_cast<int>(t));
    auto it = component_index.emplace(root, static_cast<int>(component_index.size())).first;
    a.component_of_triangle[t] = it->second;
  }
  a.components.assign(component_index.size(), Component{});
  std::vector<Vec3> origin(a.components.size());
  std::vector<char> has_origin(a.components.size(), 0);
  std::vector<int> vertex_component(vertices.size(), -1);
  std::size_t angles = 0, small_angles = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    const int c = a.component_of_triangle[t];
    if (c < 0) continue;
    Component& comp = a.components[c];
    const Vec3 &p = vertices[triangles[t][0]], &q = vertices[triangles[t][1]], &r = vertices[triangles[t][2]];
    if (!has_origin[c]) {
      origin[c] = p;
      has_origin[c] = 1;
    }
    ++comp.faces;
    comp.area += 0.5 * (q - p).cross(r - p).norm();
    comp.signed_volume += (p - origin[c]).dot((q - origin[c]).cross(r - origin[c])) / 6.0;
    for (int k = 0; k < 3; ++k) {
      const int v = triangles[t][k];
      if (vertex_component[v] != c) {
        if (vertex_component[v] < 0) ++comp.vertices;
        vertex_component[v] = c;  // a vertex in two components is a defect counted above
      }
    }
    const double angle[3] = {angle_at(p, q, r), angle_at(q, r, p), angle_at(r, p, q)};
    for (double x : angle) {
      a.min_angle_deg = std::min(a.min_angle_deg, x / kDegree);
      ++angles;
      if (x < 20.0 * kDegree) ++small_angles;
    }
  }
  // Edges: every undirected edge once (manifold or not), in the component of a triangle at it.
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].key == uses[i].key) ++j;
    ++a.components[a.component_of_triangle[uses[i].tri]].edges;
    i = j;
  }
  for (const Component& c : a.components) {
    a.area += c.area;
    a.signed_volume += c.signed_volume;
  }
  a.fraction_below_20 = angles ? static_cast<double>(small_angles) / static_cast<double>(angles) : 0.0;
  return a;
}

namespace {

// ---------------------------------------------------------------------------------------------
// The checks on one of our meshes.

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

std::size_t count_self_intersections(const SurfaceMesh& mesh, bool& built) {
  using Mesh = CGAL::Surface_mesh<K::Point_3>;
  Mesh sm;
  std::vector<Mesh::Vertex_index> vid;
  vid.reserve(mesh.vertices.size());
  for (const Vec3& p : mesh.vertices) vid.push_back(sm.add_vertex(K::Point_3(p.x(), p.y(), p.z())));
  built = true;
  for (const Triangle& t : mesh.triangles) {
    if (sm.add_face(vid[t[0]], vid[t[1]], vid[t[2]]) == Mesh::null_face()) built = false;
  }
  if (!built) return 0;  // not a manifold surface: the combinatorial checks report why
  std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(sm, std::back_inserter(pairs));
  return pairs.size();
}

// CGAL Delaunay triangulation of our vertices, with each vertex's index as info.
using DtVb = CGAL::Triangulation_vertex_base_with_info_3<int, K>;
using DtCb = CGAL::Delaunay_triangulation_cell_base_3<K>;  // keeps circumcentres, for dual()
using DtTds = CGAL::Triangulation_data_structure_3<DtVb, DtCb>;
using Delaunay = CGAL::Delaunay_triangulation_3<K, DtTds>;

Delaunay delaunay_of(const std::vector<Vec3>& points) {
  std::vector<std::pair<K::Point_3, int>> input;
  input.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    input.emplace_back(K::Point_3(points[i].x(), points[i].y(), points[i].z()), static_cast<int>(i));
  }
  return Delaunay(input.begin(), input.end());  // spatially sorted insertion
}

// Clips the segment a + t (b - a), t in [t0, t1], to an axis-aligned box (slab method).
// Returns false when it misses the box.
bool clip_to_box(const Vec3& a, const Vec3& b, const std::array<Vec3, 2>& box, double& t0, double& t1) {
  const Vec3 d = b - a;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) {
      if (a[k] < box[0][k] || a[k] > box[1][k]) return false;
      continue;
    }
    double lo = (box[0][k] - a[k]) / d[k], hi = (box[1][k] - a[k]) / d[k];
    if (lo > hi) std::swap(lo, hi);
    t0 = std::max(t0, lo);
    t1 = std::min(t1, hi);
  }
  return t0 <= t1;
}

// Does the Voronoi edge of a Delaunay facet (a segment between the circumcentres of its two
// cells, or a ray on the convex hull) meet the skin? Near-flat tetrahedra put circumcentres
// 1e17 A away, where a crossing parameter on the whole segment would carry no digits; the
// edge is first clipped to a box around the skin (which lies within its balls' box).
bool voronoi_edge_meets_skin(const Delaunay& dt, const Delaunay::Facet& f, const SkinModel& skin,
                             const std::array<Vec3, 2>& box, CellId hint) {
  const CGAL::Object dual = dt.dual(f);
  Vec3 a, b;
  double t0 = 0.0, t1 = 1.0;
  if (const K::Segment_3* s = CGAL::object_cast<K::Segment_3>(&dual)) {
    a = Vec3(s->source().x(), s->source().y(), s->source().z());
    b = Vec3(s->target().x(), s->target().y(), s->target().z());
  } else if (const K::Ray_3* r = CGAL::object_cast<K::Ray_3>(&dual)) {
    a = Vec3(r->source().x(), r->source().y(), r->source().z());
    const K::Vector_3 d = r->to_vector();
    b = a + Vec3(d.x(), d.y(), d.z()).normalized();
    t1 = HUGE_VAL;
  } else {
    ADD_FAILURE() << "dual of a facet is neither a segment nor a ray (flat triangulation?)";
    return false;
  }
  if (!clip_to_box(a, b, box, t0, t1)) return false;
  const Vec3 p = a + t0 * (b - a), q = a + t1 * (b - a);
  return !skin.segment_intersections(p, q, hint).empty();
}

// For failure messages: a facet's vertices and shells, its circumradius and where its Voronoi
// edge crosses the skin, as multiples of rho_abc = min rho of its vertices (the candidate test
// wants R < eps/(1-eps) rho_abc and a crossing within eps^2/2 rho_abc of the circumcentre).
std::string describe_facet(const Delaunay& dt, const Delaunay::Facet& f, const SkinModel& skin,
                           const SurfaceMesh& mesh) {
  std::array<int, 3> id{};
  int n = 0;
  for (int i = 0; i < 4; ++i) {
    if (i != f.second) id[n++] = f.first->vertex(i)->info();
  }
  const Vec3 &a = mesh.vertices[id[0]], &b = mesh.vertices[id[1]], &c = mesh.vertices[id[2]];
  const Vec3 w = (b - a).cross(c - a);
  const Vec3 o = a + ((c - a).squaredNorm() * w.cross(b - a) + (b - a).squaredNorm() * (c - a).cross(w)) /
                         (2.0 * w.squaredNorm());
  const double rho = std::min({mesh.local_length_scale[id[0]], mesh.local_length_scale[id[1]],
                               mesh.local_length_scale[id[2]]});
  std::ostringstream out;
  out << "vertices " << id[0] << " " << id[1] << " " << id[2] << " (shells " << mesh.vertex_shell[id[0]] << " "
      << mesh.vertex_shell[id[1]] << " " << mesh.vertex_shell[id[2]] << "), R/rho " << (a - o).norm() / rho;
  const CGAL::Object dual = dt.dual(f);
  if (const K::Segment_3* seg = CGAL::object_cast<K::Segment_3>(&dual)) {
    const Vec3 p(seg->source().x(), seg->source().y(), seg->source().z());
    const Vec3 q(seg->target().x(), seg->target().y(), seg->target().z());
    out << ", Voronoi segment of length " << (q - p).norm() / rho << " rho";
    double t0 = 0.0, t1 = 1.0;
    auto box = skin.bounding_box();
    box[0] -= Vec3::Constant(1.0);
    box[1] += Vec3::Constant(1.0);
    if (clip_to_box(p, q, box, t0, t1)) {
      const Vec3 p1 = p + t0 * (q - p), q1 = p + t1 * (q - p);
      out << " crossing the skin at |oz|/rho =";
      for (double t : skin.segment_intersections(p1, q1)) out << " " << (p1 + t * (q1 - p1) - o).norm() / rho;
    }
  } else {
    out << ", Voronoi ray";
  }
  return out.str();
}

}  // namespace

// Runs every property check on one mesh; failures name the property and the first offender.
Summary check_mesh(const SkinModel& skin, const SkinTopology& topo, const SurfaceMesh& mesh,
                   const RubParameters& params, const std::string& name, const CheckOptions& opt) {
  SCOPED_TRACE(name);
  const auto t0 = std::chrono::steady_clock::now();
  Summary sum;
  const std::size_t nv = mesh.vertices.size(), nt = mesh.triangles.size();
  EXPECT_GT(nt, 0u) << "no triangles";
  EXPECT_EQ(mesh.normals.size(), nv);
  EXPECT_EQ(mesh.local_length_scale.size(), nv);
  EXPECT_EQ(mesh.vertex_shell.size(), nv);
  EXPECT_EQ(mesh.triangle_shell.size(), nt);
  EXPECT_EQ(mesh.shells.size(), topo.shells.size());
  if (mesh.normals.size() != nv || mesh.local_length_scale.size() != nv || mesh.vertex_shell.size() != nv ||
      mesh.triangle_shell.size() != nt) {
    return sum;
  }

  // --- Combinatorics: closed, manifold, oriented.
  const Analysis& a = sum.analysis = analyse(mesh.vertices, mesh.triangles);
  EXPECT_EQ(a.degenerate_triangles, 0u) << "triangles with repeated or out-of-range vertices";
  EXPECT_EQ(a.open_or_nonmanifold_edges, 0u) << "edges not shared by exactly two triangles";
  EXPECT_EQ(a.misoriented_edges, 0u) << "edges traversed the same way by both triangles";
  EXPECT_EQ(a.nonmanifold_vertices, 0u) << "vertices whose triangles form more than one fan";
  EXPECT_EQ(a.unused_vertices, 0u) << "samples in no triangle (each sample has a restricted Voronoi cell)";

  // --- Shells: triangle and vertex shell labels agree, one component per shell.
  const int n_shells = static_cast<int>(topo.shells.size());
  std::size_t bad_labels = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    const int s = mesh.triangle_shell[t];
    if (s < 0 || s >= n_shells) {
      ++bad_labels;
      continue;
    }
    for (int v : mesh.triangles[t]) {
      if (v >= 0 && v < static_cast<int>(nv) && mesh.vertex_shell[v] != s) ++bad_labels;
    }
  }
  EXPECT_EQ(bad_labels, 0u) << "triangle_shell disagrees with vertex_shell (or is out of range)";
  std::vector<std::set<int>> components_of_shell(n_shells);
  std::vector<std::set<int>> shells_of_component(a.components.size());
  for (std::size_t t = 0; t < nt; ++t) {
    const int s = mesh.triangle_shell[t], c = a.component_of_triangle[t];
    if (s < 0 || s >= n_shells || c < 0) continue;
    components_of_shell[s].insert(c);
    shells_of_component[c].insert(s);
  }
  std::vector<int> shell_euler(n_shells, 0);
  std::vector<double> shell_volume(n_shells, 0.0);
  for (int s = 0; s < n_shells; ++s) {
    const std::size_t k = components_of_shell[s].size();
    if (k > 0) ++sum.shells_with_triangles;
    EXPECT_EQ(k, 1u) << "shell " << s << (topo.shells[s].cavity ? " (cavity)" : " (outer)") << " has " << k
                     << " connected components of triangles";
    for (int c : components_of_shell[s]) {
      shell_euler[s] += a.components[c].euler();
      shell_volume[s] += a.components[c].signed_volume;
    }
  }
  for (std::size_t c = 0; c < shells_of_component.size(); ++c) {
    EXPECT_LE(shells_of_component[c].size(), 1u) << "component " << c << " mixes shells";
  }

  // --- Topology: per shell chi = 2 - 2 genus, and the shells' genera add up to b1 (a compact
  // body in R^3 has boundary Euler characteristic 2 (b0 - b1 + b2)).
  EXPECT_EQ(sum.shells_with_triangles, static_cast<std::size_t>(topo.b0 + topo.b2))
      << "shells with triangles vs b0 + b2";
  EXPECT_EQ(a.euler(), 2 * (topo.b0 - topo.b1 + topo.b2)) << "total Euler characteristic vs 2 (b0 - b1 + b2)";
  for (int s = 0; s < n_shells; ++s) {
    EXPECT_LE(shell_euler[s], 2) << "shell " << s;
    EXPECT_EQ(shell_euler[s] % 2, 0) << "shell " << s << ": odd Euler characteristic";
  }

  // --- Orientation: outer shells enclose positive volume, cavity shells negative, and each
  // triangle's normal agrees in sign with the skin normal at its vertices.
  for (int s = 0; s < n_shells; ++s) {
    if (components_of_shell[s].empty()) continue;
    if (topo.shells[s].cavity) {
      EXPECT_LT(shell_volume[s], 0.0) << "cavity shell " << s << " oriented into the body";
    } else {
      EXPECT_GT(shell_volume[s], 0.0) << "outer shell " << s << " oriented into the body";
    }
  }
  std::size_t flipped = 0, stored_normal_bad = 0, stored_rho_bad = 0, off_skin = 0;
  double worst_distance = 0.0;
  int first_off = -1;
  CellId hint = -1;
  for (std::size_t v = 0; v < nv; ++v) {
    const Vec3& x = mesh.vertices[v];
    hint = skin.locate(x, hint);
    const double f = skin.value(x, hint);
    const Vec3 g = skin.gradient(x, hint);
    const double distance = std::abs(f) / g.norm();  // first-order distance to the skin
    if (!(distance <= 1e-9)) {
      ++off_skin;
      if (first_off < 0) first_off = static_cast<int>(v);
    }
    worst_distance = std::max(worst_distance, distance);
    if (!(mesh.normals[v].dot(g.normalized()) > 1.0 - 1e-9)) ++stored_normal_bad;
    const double rho = skin.local_length_scale(x, hint);
    if (!(std::abs(mesh.local_length_scale[v] - rho) <= 1e-9 * rho)) ++stored_rho_bad;
  }
  EXPECT_EQ(off_skin, 0u) << "vertices farther than 1e-9 A from the skin; worst " << worst_distance
                          << " A, first vertex " << first_off;
  EXPECT_EQ(stored_normal_bad, 0u) << "stored vertex normals differ from the skin normal";
  EXPECT_EQ(stored_rho_bad, 0u) << "stored local length scale differs from the skin's rho";
  for (std::size_t t = 0; t < nt; ++t) {
    const Triangle& tri = mesh.triangles[t];
    const Vec3 n = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]]).cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
    for (int v : tri) {
      if (!(n.dot(mesh.normals[v]) > 0.0)) {
        ++flipped;
        break;
      }
    }
  }
  EXPECT_EQ(flipped, 0u) << "triangles whose normal disagrees with a vertex's skin normal";

  // --- No self-intersections.
  bool built = false;
  const std::size_t crossings = count_self_intersections(mesh, built);
  EXPECT_TRUE(built) << "CGAL::Surface_mesh refused some triangles (not a manifold)";
  EXPECT_EQ(crossings, 0u) << "self-intersecting triangle pairs";

  // --- Empty gamma-balls: |p - q| >= gamma max(rho(p), rho(q)) for all pairs of samples. A
  // uniform grid with cells of gamma max rho finds every pair closer than that in the 27
  // neighbouring cells.
  {
    double max_rho = 0.0;
    for (double r : mesh.local_length_scale) max_rho = std::max(max_rho, r);
    const double h = params.gamma * max_rho;
    std::unordered_map<std::uint64_t, std::vector<int>> grid;
    auto cell_of = [h](double c) { return static_cast<std::int64_t>(std::floor(c / h)); };
    auto key_of = [](std::int64_t i, std::int64_t j, std::int64_t k) {
      const std::uint64_t mask = (1u << 21) - 1;
      return ((static_cast<std::uint64_t>(i + (1 << 20)) & mask) << 42) |
             ((static_cast<std::uint64_t>(j + (1 << 20)) & mask) << 21) |
             (static_cast<std::uint64_t>(k + (1 << 20)) & mask);
    };
    for (std::size_t v = 0; v < nv; ++v) {
      const Vec3& p = mesh.vertices[v];
      grid[key_of(cell_of(p.x()), cell_of(p.y()), cell_of(p.z()))].push_back(static_cast<int>(v));
    }
    std::size_t violations = 0;
    double worst_ratio = HUGE_VAL;
    for (std::size_t v = 0; v < nv; ++v) {
      const Vec3& p = mesh.vertices[v];
      const std::int64_t ci = cell_of(p.x()), cj = cell_of(p.y()), ck = cell_of(p.z());
      for (std::int64_t i = ci - 1; i <= ci + 1; ++i)
        for (std::int64_t j = cj - 1; j <= cj + 1; ++j)
          for (std::int64_t k = ck - 1; k <= ck + 1; ++k) {
            const auto it = grid.find(key_of(i, j, k));
            if (it == grid.end()) continue;
            for (int w : it->second) {
              if (w <= static_cast<int>(v)) continue;
              const double d = (mesh.vertices[w] - p).norm();
              const double rr = params.gamma * std::max(mesh.local_length_scale[v], mesh.local_length_scale[w]);
              worst_ratio = std::min(worst_ratio, d / rr);
              if (d < rr * (1.0 - 1e-9)) ++violations;
            }
          }
    }
    EXPECT_EQ(violations, 0u) << "sample pairs inside each other's gamma-ball; smallest |p-q| / (gamma rho) "
                              << worst_ratio;
  }

  // --- Restricted Delaunay: every triangle is a Delaunay facet of the vertices and its Voronoi
  // edge meets the skin.
  {
    const Delaunay dt = delaunay_of(mesh.vertices);
    std::vector<Delaunay::Vertex_handle> handle(nv);
    for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) handle[v->info()] = v;
    EXPECT_EQ(dt.number_of_vertices(), nv) << "duplicate vertices";
    auto box = skin.bounding_box();
    box[0] -= Vec3::Constant(1.0);  // a margin: the clipped edge must reach past every crossing
    box[1] += Vec3::Constant(1.0);
    std::size_t not_delaunay = 0, not_restricted = 0;
    std::set<std::array<int, 3>> mesh_keys;
    for (const Triangle& tri : mesh.triangles) {
      std::array<int, 3> key = tri;
      std::sort(key.begin(), key.end());
      mesh_keys.insert(key);
      Delaunay::Cell_handle c;
      int i = 0, j = 0, k = 0;
      const Delaunay::Vertex_handle none;
      if (handle[tri[0]] == none || handle[tri[1]] == none || handle[tri[2]] == none ||
          !dt.is_facet(handle[tri[0]], handle[tri[1]], handle[tri[2]], c, i, j, k)) {
        ++not_delaunay;
        continue;
      }
      const Delaunay::Facet f(c, 6 - i - j - k);
      if (!voronoi_edge_meets_skin(dt, f, skin, box, skin.locate(mesh.vertices[tri[0]]))) ++not_restricted;
    }
    EXPECT_EQ(not_delaunay, 0u) << "mesh triangles that are not Delaunay facets of the vertices";
    EXPECT_EQ(not_restricted, 0u) << "mesh triangles whose Voronoi edge misses the skin";
    if (opt.full_restricted_delaunay) {
      std::size_t missing = 0;
      std::ostringstream examples;
      CellId h = -1;
      for (auto f = dt.finite_facets_begin(); f != dt.finite_facets_end(); ++f) {
        std::array<int, 3> key{};
        int n = 0;
        for (int i = 0; i < 4; ++i) {
          if (i != f->second) key[n++] = f->first->vertex(i)->info();
        }
        std::sort(key.begin(), key.end());
        if (mesh_keys.count(key)) continue;
        h = skin.locate(mesh.vertices[key[0]], h);
        if (voronoi_edge_meets_skin(dt, *f, skin, box, h)) {
          if (missing++ < 3) examples << "\n    " << describe_facet(dt, *f, skin, mesh);
        }
      }
      EXPECT_EQ(missing, 0u) << "restricted Delaunay facets missing from the mesh; first ones:" << examples.str();
    }
  }

  // --- Quality: the paper's bound from empty gamma-balls and small circumradii.
  const double bound =
      std::asin(params.gamma * (1.0 - params.epsilon) / (2.0 * params.epsilon)) / kDegree;
  EXPECT_GE(a.min_angle_deg, bound - 1.0) << "minimum angle vs arcsin(gamma (1 - eps) / (2 eps)) = " << bound;

  sum.check_seconds = seconds_since(t0);
  if (opt.print) {
    std::cout << "  [" << name << "] shells " << sum.shells_with_triangles << "/" << n_shells << ", chi " << a.euler()
              << " (betti " << topo.b0 << " " << topo.b1 << " " << topo.b2 << "), area " << a.area << " A^2, volume "
              << a.signed_volume << " A^3, min angle " << a.min_angle_deg << " deg (bound " << bound
              << "), max |f|/|grad f| " << worst_distance << " A, checks " << sum.check_seconds << " s\n";
  }
  return sum;
}

Meshed mesh_atoms(const Atoms& atoms, const SkinParameters& sp, const RubParameters& rp) {
  auto t0 = std::chrono::steady_clock::now();
  SkinModel skin(atoms.centers, atoms.radii, sp);
  const double t_model = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  SkinTopology topo = compute_topology(skin);
  const double t_topo = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  RubResult result = rub_mesh(skin, topo, rp);
  const double t_mesh = seconds_since(t0);
  return Meshed{std::move(skin), std::move(topo), std::move(result), t_model, t_topo, t_mesh};
}

// The mesher warns about shells it could not seed or close; a good input gives none.
void expect_no_warnings(const Meshed& m, const std::string& name) {
  for (const std::string& w : m.result.warnings) ADD_FAILURE() << name << ": mesher warning: " << w;
}

void print_row(const std::string& name, std::size_t atoms, const Meshed& m, const Summary& s) {
  std::cout << std::fixed << std::setprecision(3) << "RUB " << std::left << std::setw(22) << name << std::right
            << " atoms " << std::setw(6) << atoms << "  shells " << std::setw(3) << s.shells_with_triangles
            << "  vertices " << std::setw(7) << m.result.mesh.vertices.size() << "  triangles " << std::setw(7)
            << m.result.mesh.triangles.size() << "  min angle " << std::setprecision(2) << s.analysis.min_angle_deg
            << "  <20deg " << std::setprecision(3) << 100.0 * s.analysis.fraction_below_20 << " %  mesh "
            << m.seconds_mesh << " s (model " << m.seconds_model << " s, topology " << m.seconds_topology
            << " s)\n"
            << std::defaultfloat;
}

namespace {

template <class T>
void put_vector(std::string& out, const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  const std::uint64_t n = v.size();
  out.append(reinterpret_cast<const char*>(&n), sizeof n);
  out.append(reinterpret_cast<const char*>(v.data()), n * sizeof(T));
}

// Eigen vectors are not trivially copyable: sent as plain coordinate triples.
void put_vector(std::string& out, const std::vector<Vec3>& v) {
  std::vector<std::array<double, 3>> plain(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) plain[i] = {v[i].x(), v[i].y(), v[i].z()};
  put_vector(out, plain);
}

template <class T>
bool get_vector(const std::string& in, std::size_t& pos, std::vector<T>& v) {
  std::uint64_t n = 0;
  if (pos + sizeof n > in.size()) return false;
  std::memcpy(&n, in.data() + pos, sizeof n);
  pos += sizeof n;
  if (n > (in.size() - pos) / sizeof(T)) return false;
  v.resize(n);
  std::memcpy(static_cast<void*>(v.data()), in.data() + pos, n * sizeof(T));
  pos += n * sizeof(T);
  return true;
}

bool get_vector(const std::string& in, std::size_t& pos, std::vector<Vec3>& v) {
  std::vector<std::array<double, 3>> plain;
  if (!get_vector(in, pos, plain)) return false;
  v.clear();
  for (const auto& p : plain) v.emplace_back(p[0], p[1], p[2]);
  return true;
}

}  // namespace

Isolated mesh_isolated(const Atoms& atoms, const SkinParameters& sp, const RubParameters& rp, double timeout_seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  const volume::IsolationLimits limits{static_cast<unsigned>(std::ceil(timeout_seconds)), 0};
  const volume::IsolatedOutcome outcome = volume::run_isolated(
      [&](const volume::SendPartial&) {
        const SkinModel skin(atoms.centers, atoms.radii, sp);
        const SkinTopology topo = compute_topology(skin);
        const RubResult result = rub_mesh(skin, topo, rp);
        std::string warnings;
        for (const std::string& w : result.warnings) warnings += w + "\n";
        std::string out;
        put_vector(out, std::vector<char>(warnings.begin(), warnings.end()));
        put_vector(out, result.mesh.vertices);
        put_vector(out, result.mesh.normals);
        put_vector(out, result.mesh.local_length_scale);
        put_vector(out, result.mesh.vertex_shell);
        put_vector(out, result.mesh.triangles);
        put_vector(out, result.mesh.triangle_shell);
        return out;
      },
      limits);
  Isolated iso;
  iso.seconds = seconds_since(t0);
  if (outcome.timed_out_after > 0) {
    iso.outcome = Isolated::Outcome::timed_out;
    iso.message = "no result after " + std::to_string(outcome.timed_out_after) + " s";
    return iso;
  }
  if (!outcome.finished) {
    iso.outcome = outcome.error.empty() ? Isolated::Outcome::crashed : Isolated::Outcome::threw;
    iso.message = outcome.error.empty() ? volume::describe_failure(outcome) : outcome.error;
    return iso;
  }
  std::size_t pos = 0;
  std::vector<char> warnings;
  const std::string& in = outcome.payload;
  const bool parsed = get_vector(in, pos, warnings) && get_vector(in, pos, iso.mesh.vertices) &&
                      get_vector(in, pos, iso.mesh.normals) && get_vector(in, pos, iso.mesh.local_length_scale) &&
                      get_vector(in, pos, iso.mesh.vertex_shell) && get_vector(in, pos, iso.mesh.triangles) &&
                      get_vector(in, pos, iso.mesh.triangle_shell);
  if (!parsed) {
    iso.outcome = Isolated::Outcome::crashed;
    iso.message = "a malformed result";
    return iso;
  }
  iso.warnings.assign(warnings.begin(), warnings.end());
  iso.outcome = Isolated::Outcome::meshed;
  return iso;
}

namespace {

using CgalSkin = CGAL::Skin_surface_3<CGAL::Skin_surface_traits_3<K>>;
using CgalPolyhedron = CGAL::Polyhedron_3<K, CGAL::Skin_surface_polyhedral_items_3<CgalSkin>>;

}  // namespace

CgalMesh cgal_skin_mesh(const SkinModel& skin, int subdivisions, bool pad) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<CgalSkin::Weighted_point> balls;
  for (std::size_t i = 0; i < skin.num_balls(); ++i) {
    const Vec3 c = skin.ball_center(i);
    const double r = skin.ball_radius(i);
    balls.emplace_back(K::Point_3(c.x(), c.y(), c.z()), r * r);  // weight R^2 = 2 (r_atom + probe)^2
  }
  const auto box = skin.bounding_box();
  const Vec3 mid = 0.5 * (box[0] + box[1]);
  const double far = 20.0 * (box[1] - box[0]).norm() + 50.0;
  if (pad) {
    for (int i = 0; i < 6; ++i) {
      Vec3 p = mid;
      p[i / 2] += (i % 2 ? far : -far);
      balls.emplace_back(K::Point_3(p.x(), p.y(), p.z()), 0.01);
    }
  }
  CgalSkin cgal(balls.begin(), balls.end(), skin.parameters().shrink, /*grow_balls=*/false);
  CgalPolyhedron poly;
  CGAL::mesh_skin_surface_3(cgal, poly);
  CGAL::subdivide_skin_surface_mesh_3(cgal, poly, subdivisions);
  CgalMesh out;
  out.seconds = seconds_since(t0);

  std::unordered_map<const void*, int> index;
  for (auto v = poly.vertices_begin(); v != poly.vertices_end(); ++v) {
    index.emplace(&*v, static_cast<int>(out.vertices.size()));
    out.vertices.emplace_back(v->point().x(), v->point().y(), v->point().z());
  }
  const double keep_within = 0.5 * far;  // drops the padding balls' components
  for (auto f = poly.facets_begin(); f != poly.facets_end(); ++f) {
    std::vector<int> ids;
    auto h = f->facet_begin();
    do {
      ids.push_back(index.at(&*h->vertex()));
    } while (++h != f->facet_begin());
    if (pad && (out.vertices[ids[0]] - mid).norm() > keep_within) continue;
    for (std::size_t k = 1; k + 1 < ids.size(); ++k) out.triangles.push_back({ids[0], ids[k], ids[k + 1]});
  }
  return out;
}

std::string sorted_list(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  std::ostringstream s;
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? " " : "") << v[i];
  return s.str();
}

void expect_same_mesh(const RubResult& a, const RubResult& b, const std::string& what) {
  SCOPED_TRACE(what);
  const SurfaceMesh &x = a.mesh, &y = b.mesh;
  ASSERT_EQ(x.vertices.size(), y.vertices.size());
  ASSERT_EQ(x.triangles.size(), y.triangles.size());
  // memcmp: bit-identical, not merely equal (== would accept -0 for 0).
  EXPECT_EQ(std::memcmp(x.vertices.data(), y.vertices.data(), x.vertices.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(x.normals.data(), y.normals.data(), x.normals.size() * sizeof(Vec3)), 0);
  EXPECT_TRUE(x.triangles == y.triangles);
  EXPECT_TRUE(x.triangle_shell == y.triangle_shell);
  EXPECT_TRUE(a.delaunay.tetrahedra == b.delaunay.tetrahedra);
}


}  // namespace skinmesh::test
