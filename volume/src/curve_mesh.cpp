// Second-order (ten-node) form of a finished straight mesh: a node per edge, on the skin for
// the edges of molecular- and cavity-surface triangles, on the outer sphere for its edges, at
// the midpoint elsewhere; then tets whose Jacobian could vanish are straightened locally.
//
// Validity is checked on the Jacobian determinant's Bezier control values rather than at a few
// points: a P2 tet's determinant is a cubic over the reference tet, and since the cubic
// Bernstein basis is a partition of unity, positive control values guarantee a positive
// determinant everywhere in the element (sampling at nodes would not).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "skinmesh/volume/volume.hpp"

namespace skinmesh::volume {

namespace {

// VTK's edge order of a tet (vtkQuadraticTetra): node 4 + k sits on the edge kTetEdges[k].
constexpr int kTetEdges[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
// ... and of a triangle (vtkQuadraticTriangle): node 3 + k on kTriangleEdges[k].
constexpr int kTriangleEdges[3][2] = {{0, 1}, {1, 2}, {2, 0}};

// Node slot (4..9) of the edge between local vertices i != j of a tet.
int tet_edge_slot(int i, int j) {
  for (int k = 0; k < 6; ++k) {
    const int a = kTetEdges[k][0], b = kTetEdges[k][1];
    if ((a == i && b == j) || (a == j && b == i)) return 4 + k;
  }
  return -1;
}

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

double det3(const Vec3& a, const Vec3& b, const Vec3& c) { return a.dot(b.cross(c)); }

// Where an edge's node belongs.
enum class EdgeKind : std::uint8_t { straight, skin, sphere };

// The edges of the tets (each once) and, per tet and per boundary triangle, the edge ids in
// VTK's node order.
struct EdgeTable {
  std::vector<std::array<int, 2>> edges;
  std::vector<std::array<int, 6>> tet_edges;
  std::vector<std::array<int, 3>> triangle_edges;
};

EdgeTable build_edges(const VolumeMesh& mesh) {
  EdgeTable table;
  std::unordered_map<std::uint64_t, int> id_of;
  id_of.reserve(mesh.tets.size() * 2);
  auto edge_id = [&](int a, int b) {
    const auto [it, fresh] = id_of.try_emplace(edge_key(a, b), static_cast<int>(table.edges.size()));
    if (fresh) table.edges.push_back({std::min(a, b), std::max(a, b)});
    return it->second;
  };
  table.tet_edges.resize(mesh.tets.size());
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    const auto& v = mesh.tets[t];
    for (int k = 0; k < 6; ++k) table.tet_edges[t][k] = edge_id(v[kTetEdges[k][0]], v[kTetEdges[k][1]]);
  }
  table.triangle_edges.resize(mesh.boundary_triangles.size());
  for (std::size_t t = 0; t < mesh.boundary_triangles.size(); ++t) {
    const auto& v = mesh.boundary_triangles[t];
    for (int k = 0; k < 3; ++k) {
      table.triangle_edges[t][k] = edge_id(v[kTriangleEdges[k][0]], v[kTriangleEdges[k][1]]);
    }
  }
  return table;
}

// Skin edges from the molecular and cavity surface, sphere edges from an outer sphere; a box's
// faces are flat, so their edges stay straight.
std::vector<EdgeKind> classify_edges(const VolumeMesh& mesh, const EdgeTable& table, const DomainInfo& domain) {
  std::vector<EdgeKind> kind(table.edges.size(), EdgeKind::straight);
  for (std::size_t t = 0; t < mesh.boundary_triangles.size(); ++t) {
    const int marker = mesh.boundary_marker[t];
    EdgeKind k = EdgeKind::straight;
    if (marker == kBoundaryMolecularSurface || marker == kBoundaryCavitySurface) k = EdgeKind::skin;
    if (marker == kBoundaryOuter && domain.shape == OuterShape::sphere) k = EdgeKind::sphere;
    if (k == EdgeKind::straight) continue;
    for (int e : table.triangle_edges[t]) kind[e] = k;
  }
  return kind;
}

// Distance estimate of x from the skin, |f| / |grad f| (exact to first order near the skin).
double skin_distance(const surface::SkinModel& skin, const Vec3& x) {
  const surface::CellId cell = skin.locate(x);
  const double g = skin.gradient(x, cell).norm();
  return g > 0.0 ? std::abs(skin.value(x, cell)) / g : std::abs(skin.value(x, cell));
}

// A node within this distance of the skin counts as on it.
constexpr double kSkinTolerance = 1e-9;

// The node of a skin edge: its midpoint projected onto the skin along the normal. Returns false
// (node left at the midpoint) when the projection is missing, lands farther than half the
// edge's length away (another part of the skin) or is not within kSkinTolerance of the skin.
bool project_onto_skin(const surface::SkinModel& skin, const Vec3& a, const Vec3& b, Vec3& node,
                       double& distance) {
  const Vec3 mid = 0.5 * (a + b);
  const double length = (b - a).norm();
  const std::optional<Vec3> p = skin.project(mid, length);
  if (!p || (*p - mid).norm() > 0.5 * length) return false;
  distance = skin_distance(skin, *p);
  if (distance > kSkinTolerance) return false;
  node = *p;
  return true;
}

// The ten nodes of tet t with the edge nodes at straight + blend * (exact - straight).
std::array<Vec3, 10> tet_nodes(const VolumeMesh& mesh, const EdgeTable& table, std::size_t t,
                               const std::vector<Vec3>& exact, const std::vector<double>& blend) {
  std::array<Vec3, 10> nodes;
  for (int k = 0; k < 4; ++k) nodes[k] = mesh.points[mesh.tets[t][k]];
  for (int k = 0; k < 6; ++k) {
    const int e = table.tet_edges[t][k];
    const Vec3 mid = 0.5 * (mesh.points[table.edges[e][0]] + mesh.points[table.edges[e][1]]);
    nodes[4 + k] = mid + blend[e] * (exact[e] - mid);
  }
  return nodes;
}

double min_coefficient(const std::array<Vec3, 10>& nodes) {
  const auto b = jacobian_bezier_coefficients(nodes);
  return *std::min_element(b.begin(), b.end());
}

// Tets around each edge, as offsets into one array.
struct EdgeTets {
  std::vector<int> offsets, tets;
};

EdgeTets tets_around_edges(const EdgeTable& table) {
  EdgeTets around;
  around.offsets.assign(table.edges.size() + 1, 0);
  for (const auto& te : table.tet_edges)
    for (int e : te) ++around.offsets[e + 1];
  for (std::size_t e = 0; e < table.edges.size(); ++e) around.offsets[e + 1] += around.offsets[e];
  around.tets.resize(around.offsets.back());
  std::vector<int> fill(around.offsets.begin(), around.offsets.end() - 1);
  for (std::size_t t = 0; t < table.tet_edges.size(); ++t)
    for (int e : table.tet_edges[t]) around.tets[fill[e]++] = static_cast<int>(t);
  return around;
}

// Pulls the curved edges of every invalid tet back toward straight in steps of a quarter of the
// offset, rechecking the tets around each changed edge, until every tet is valid. It ends: each
// blend only falls, and with all blends 0 the mesh is the straight one, whose tets are
// positively oriented. Returns the number of tets that had to be fixed.
std::size_t straighten_invalid_tets(const VolumeMesh& mesh, const EdgeTable& table,
                                    const std::vector<Vec3>& exact, std::vector<double>& blend) {
  constexpr double kStep = 0.25;
  const EdgeTets around = tets_around_edges(table);
  std::vector<char> fixed(mesh.tets.size(), 0);
  std::vector<int> queue;
  std::vector<char> queued(mesh.tets.size(), 0);
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    bool curved = false;
    for (int e : table.tet_edges[t]) curved |= blend[e] > 0.0;
    if (curved) {
      queue.push_back(static_cast<int>(t));
      queued[t] = 1;
    }
  }
  std::size_t count = 0;
  while (!queue.empty()) {
    const int t = queue.back();
    queue.pop_back();
    queued[t] = 0;
    if (min_coefficient(tet_nodes(mesh, table, t, exact, blend)) > 0.0) continue;
    if (!fixed[t]) ++count;
    fixed[t] = 1;
    for (int e : table.tet_edges[t]) {
      if (blend[e] <= 0.0) continue;
      blend[e] = std::max(0.0, blend[e] - kStep);
      for (int i = around.offsets[e]; i < around.offsets[e + 1]; ++i) {
        const int n = around.tets[i];
        if (!queued[n]) {
          queued[n] = 1;
          queue.push_back(n);
        }
      }
    }
  }
  return count;
}

// Where each edge's node belongs (exact) and how far toward it the node goes (blend: 1 there,
// 0 at the straight midpoint), as curve_mesh starts and straightening changes them.
struct EdgeTargets {
  std::vector<Vec3> exact;
  std::vector<double> blend;
  std::vector<double> skin_gap;  // |f| / |grad f| of each projected skin node
};

// Skin edges' nodes projected onto the skin, sphere edges' onto the sphere, the rest at their
// midpoints; counts the edges of each kind and the failed projections in report.
EdgeTargets place_edge_nodes(const VolumeMesh& mesh, const EdgeTable& table, const std::vector<EdgeKind>& kind,
                             const DomainInfo& domain, const surface::SkinModel& skin, CurvingReport& report) {
  const std::size_t n_edges = table.edges.size();
  EdgeTargets targets{std::vector<Vec3>(n_edges), std::vector<double>(n_edges, 0.0),
                      std::vector<double>(n_edges, 0.0)};
  for (std::size_t e = 0; e < n_edges; ++e) {
    const Vec3& a = mesh.points[table.edges[e][0]];
    const Vec3& b = mesh.points[table.edges[e][1]];
    targets.exact[e] = 0.5 * (a + b);
    if (kind[e] == EdgeKind::skin) {
      ++report.skin_edges;
      if (project_onto_skin(skin, a, b, targets.exact[e], targets.skin_gap[e])) {
        targets.blend[e] = 1.0;
      } else {
        ++report.unprojected_edges;
      }
    } else if (kind[e] == EdgeKind::sphere) {
      ++report.sphere_edges;
      targets.exact[e] = domain.centre + domain.radius * (targets.exact[e] - domain.centre).normalized();
      targets.blend[e] = 1.0;
    }
  }
  report.edge_nodes = n_edges;
  return targets;
}

// The node positions and the ten- and six-node element lists (edge e's node is point
// mesh.points.size() + e).
CurvedMesh assemble_curved_mesh(const VolumeMesh& mesh, const EdgeTable& table, const EdgeTargets& targets) {
  CurvedMesh curved;
  curved.edges = table.edges;
  curved.edge_nodes.resize(table.edges.size());
  for (std::size_t e = 0; e < table.edges.size(); ++e) {
    const Vec3 mid = 0.5 * (mesh.points[table.edges[e][0]] + mesh.points[table.edges[e][1]]);
    curved.edge_nodes[e] = mid + targets.blend[e] * (targets.exact[e] - mid);
  }
  const int first_node = static_cast<int>(mesh.points.size());
  curved.tets.resize(mesh.tets.size());
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    for (int k = 0; k < 4; ++k) curved.tets[t][k] = mesh.tets[t][k];
    for (int k = 0; k < 6; ++k) curved.tets[t][4 + k] = first_node + table.tet_edges[t][k];
  }
  curved.triangles.resize(mesh.boundary_triangles.size());
  for (std::size_t t = 0; t < mesh.boundary_triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) curved.triangles[t][k] = mesh.boundary_triangles[t][k];
    for (int k = 0; k < 3; ++k) curved.triangles[t][3 + k] = first_node + table.triangle_edges[t][k];
  }
  return curved;
}

// The final figures: distances of the nodes left on the skin and the sphere, every tet's
// smallest control value against its straight volume, and the tets still invalid (none, unless
// the straight mesh itself had a tet of volume <= 0).
void measure_curved_mesh(const VolumeMesh& mesh, const EdgeTable& table, const std::vector<EdgeKind>& kind,
                         const EdgeTargets& targets, const DomainInfo& domain, const CurvedMesh& curved,
                         CurvingReport& report) {
  for (std::size_t e = 0; e < table.edges.size(); ++e) {
    if (kind[e] == EdgeKind::straight || targets.blend[e] != 1.0) continue;
    if (kind[e] == EdgeKind::skin) {
      report.max_skin_distance = std::max(report.max_skin_distance, targets.skin_gap[e]);
    } else {
      report.max_sphere_distance = std::max(
          report.max_sphere_distance, std::abs((curved.edge_nodes[e] - domain.centre).norm() - domain.radius));
    }
  }
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    const std::array<Vec3, 10> nodes = tet_nodes(mesh, table, t, targets.exact, targets.blend);
    const double straight = det3(nodes[1] - nodes[0], nodes[2] - nodes[0], nodes[3] - nodes[0]);
    const double lowest = min_coefficient(nodes);
    report.invalid_tets += lowest <= 0.0;
    if (straight > 0.0) report.min_scaled_jacobian = std::min(report.min_scaled_jacobian, lowest / straight);
  }
}

}  // namespace

std::array<double, 20> jacobian_bezier_coefficients(const std::array<Vec3, 10>& nodes) {
  // Quadratic Bezier control points: the vertices, and for edge ij the point whose quadratic
  // through the two vertices passes through the edge node at t = 1/2.
  Vec3 control[4][4];
  for (int i = 0; i < 4; ++i) control[i][i] = nodes[i];
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      control[i][j] = control[j][i] = 2.0 * nodes[tet_edge_slot(i, j)] - 0.5 * (nodes[i] + nodes[j]);
    }
  }
  // Column k of the Jacobian (derivative along reference axis k = vertex k minus vertex 0) is
  // linear: sum_i lambda_i d[k][i], d[k][i] = 2 (control[i][k] - control[i][0]).
  Vec3 d[4][4];
  for (int k = 1; k < 4; ++k)
    for (int i = 0; i < 4; ++i) d[k][i] = 2.0 * (control[i][k] - control[i][0]);
  // det J = sum over (i, j, l) of lambda_i lambda_j lambda_l det[d1i, d2j, d3l]; collect the
  // monomials lambda^g (|g| = 3) and turn them into Bernstein coefficients (times g! / 3!).
  static const auto index_of = [] {
    std::array<int, 256> index{};
    int n = 0;
    for (int a = 3; a >= 0; --a)
      for (int b = 3 - a; b >= 0; --b)
        for (int c = 3 - a - b; c >= 0; --c) index[a * 64 + b * 16 + c * 4 + (3 - a - b - c)] = n++;
    return index;
  }();
  std::array<double, 20> monomial{};
  std::array<double, 20> factor{};
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      for (int l = 0; l < 4; ++l) {
        int g[4] = {0, 0, 0, 0};
        ++g[i];
        ++g[j];
        ++g[l];
        const int n = index_of[g[0] * 64 + g[1] * 16 + g[2] * 4 + g[3]];
        monomial[n] += det3(d[1][i], d[2][j], d[3][l]);
        static const int fact[4] = {1, 1, 2, 6};
        factor[n] = fact[g[0]] * fact[g[1]] * fact[g[2]] * fact[g[3]] / 6.0;
      }
    }
  }
  std::array<double, 20> bezier{};
  for (int n = 0; n < 20; ++n) bezier[n] = monomial[n] * factor[n];
  return bezier;
}

CurvedMesh curve_mesh(const VolumeMesh& mesh, const DomainInfo& domain, const surface::SkinModel& skin,
                      CurvingReport& report) {
  report = CurvingReport{};
  report.order = 2;
  const EdgeTable table = build_edges(mesh);
  const std::vector<EdgeKind> kind = classify_edges(mesh, table, domain);
  EdgeTargets targets = place_edge_nodes(mesh, table, kind, domain, skin, report);
  for (const auto& te : table.tet_edges) {
    report.curved_tets += std::any_of(te.begin(), te.end(), [&](int e) { return targets.blend[e] > 0.0; });
  }
  const std::vector<double> placed = targets.blend;
  report.straightened_tets = straighten_invalid_tets(mesh, table, targets.exact, targets.blend);
  for (std::size_t e = 0; e < placed.size(); ++e) report.straightened_edges += placed[e] > targets.blend[e];
  const CurvedMesh curved = assemble_curved_mesh(mesh, table, targets);
  measure_curved_mesh(mesh, table, kind, targets, domain, curved, report);
  return curved;
}

}  // namespace skinmesh::volume
