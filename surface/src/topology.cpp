// Betti numbers and shells of the skin body from the alpha complex K_0 (alpha = 0) of the
// regular triangulation: the body is homotopy equivalent to K_0, so b0 counts components of
// K_0, b2 the bounded components of its complement, and b1 = b0 + b2 - chi(K_0).
// Membership in K_0 is decided exactly: CGAL's Fixed_alpha_shape_3 (filtered exact predicates)
// in dimension 3, exact rationals for the flat cases (fewer than four atoms, or coplanar ones).
#include <algorithm>
#include <cmath>
#include <map>

#include "alpha_complex.hpp"
#include "skin_model_impl.hpp"
#include "skinmesh/surface/topology.hpp"

namespace skinmesh::surface {

namespace {

// Exact K_0 membership for edges and triangles of a flat (dimension < 3) regular triangulation.
struct FlatComplex {
  std::vector<bool> in_complex;  // per mixed cell id
};

using exact::dot;
using exact::Q;
using exact::QVec;
using exact::qv;
using exact::sub;

// Exact focus offset y = z_X - c_a and w_X for an edge or triangle.
void exact_focus(const SkinModel::Impl& m, CellId c, int k, QVec& y, Q& wx) {
  exact::focus(m.centers, m.weights, m.verts[c], k, y, wx);
}

FlatComplex flat_complex(const SkinModel::Impl& m) {
  FlatComplex fc;
  fc.in_complex.assign(m.dim_begin[4], false);
  for (int k = 2; k >= 0; --k)
    for (CellId c = m.dim_begin[k]; c < m.dim_begin[k + 1]; ++c) {
      bool in = false;
      for (int j = m.up_begin[c]; j < m.up_begin[c + 1] && !in; ++j) in = fc.in_complex[m.up_cell[j]];
      if (!in && k == 0) {
        // A vertex is in K_0 when its ball meets its power cell; with no coface in K_0 that
        // happens exactly when its centre lies in its own power cell.
        const int a = m.verts[c][0];
        const QVec ca = qv(m.centers[a]);
        in = true;
        for (int j = m.up_begin[c]; j < m.up_begin[c + 1] && in; ++j) {
          const int v = m.up_vertex[j];
          const QVec dv = sub(ca, qv(m.centers[v]));
          if (dot(dv, dv) - Q(m.weights[v]) < -Q(m.weights[a])) in = false;
        }
      } else if (!in) {
        QVec y;
        Q wx;
        exact_focus(m, c, k, y, wx);
        in = wx >= 0;
        // Attached (some link vertex strictly inside the orthogonal sphere): then it only
        // enters the complex with a coface.
        const QVec z = {Q(m.centers[m.verts[c][0]].x()) + y.x, Q(m.centers[m.verts[c][0]].y()) + y.y,
                        Q(m.centers[m.verts[c][0]].z()) + y.z};
        const Q pa = dot(y, y) - Q(m.weights[m.verts[c][0]]);
        for (int j = m.up_begin[c]; j < m.up_begin[c + 1] && in; ++j) {
          const int v = m.up_vertex[j];
          const QVec dv = sub(z, qv(m.centers[v]));
          if (dot(dv, dv) - Q(m.weights[v]) < pa) in = false;
        }
      }
      fc.in_complex[c] = in;
    }
  return fc;
}

// Body component of a point on the skin: the touching ball's centre p lies in delta_X and in one
// of the balls of X; that ball's component is the point's.
int surface_point_component(const SkinModel& skin, const Vec3& x, CellId c, const std::vector<int>& ball_comp) {
  const auto& m = model_impl(skin);
  const int k = m.dim(c);
  const Vec3 p = m.focus[c] + m.par(c, k, x - m.focus[c]) / (1.0 - m.params.shrink);
  int best = m.verts[c][0];
  double best_pow = HUGE_VAL;
  for (int i = 0; i <= k; ++i) {
    const int b = m.verts[c][i];
    const double pw = (p - m.centers[b]).squaredNorm() - m.weights[b];
    if (pw < best_pow) {
      best_pow = pw;
      best = b;
    }
  }
  return ball_comp[best];
}

// Where the segment from p to target (inside box) enters box; p itself when it is inside. Points
// outside the balls' box are outside the body and joined to infinity, so the probe may start
// there: the orthocentre of a sliver tetrahedron lies 1e16 A away, where a crossing parameter
// on the whole segment would carry no digits.
Vec3 clip_to_box(const Vec3& p, const Vec3& target, const std::array<Vec3, 2>& box) {
  double t0 = 0.0;
  const Vec3 d = target - p;
  for (int k = 0; k < 3; ++k) {
    if (p[k] < box[0][k] && d[k] > 0) t0 = std::max(t0, (box[0][k] - p[k]) / d[k]);
    if (p[k] > box[1][k] && d[k] < 0) t0 = std::max(t0, (box[1][k] - p[k]) / d[k]);
  }
  return t0 > 0.0 ? Vec3(p + std::min(t0, 1.0) * d) : p;
}

// The balls' bounding box grown by 1 A: probes start on it or inside.
std::array<Vec3, 2> probe_box(const SkinModel& skin) {
  auto box = skin.bounding_box();
  box[0] -= Vec3::Constant(1.0);
  box[1] += Vec3::Constant(1.0);
  return box;
}

// Where the segment from outside (a point outside the body) to the centre of ball first meets
// the skin, with its mixed cell; false when it does not. box: probe_box(skin).
bool first_crossing(const SkinModel& skin, const std::array<Vec3, 2>& box, const Vec3& outside, int ball, Vec3& x,
                    CellId& cell) {
  const Vec3 target = skin.ball_center(static_cast<std::size_t>(ball));
  const Vec3 p = clip_to_box(outside, target, box);
  const auto roots = skin.segment_intersections(p, target);
  if (roots.empty()) return false;
  x = p + roots.front() * (target - p);
  cell = skin.locate(x);
  return true;
}

// The orthocentre of a tetrahedron of the regular triangulation (sorted balls): the focus of the
// same tetrahedron of the skin model, computed exactly there when it is a sliver.
Vec3 orthocentre(const SkinModel::Impl& m, const std::array<int, 4>& key) {
  const auto first = m.verts.begin() + m.dim_begin[3], last = m.verts.begin() + m.dim_begin[4];
  const auto it = std::lower_bound(first, last, key);
  if (it != last && *it == key) return m.focus[static_cast<std::size_t>(it - m.verts.begin())];
  std::array<cgal::Weighted_point, 4> p;
  for (int i = 0; i < 4; ++i) {
    const Vec3& c = m.centers[key[i]];
    p[i] = cgal::Weighted_point(cgal::Bare_point(c.x(), c.y(), c.z()), m.weights[key[i]]);
  }
  const auto q = cgal::K().construct_weighted_circumcenter_3_object()(p[0], p[1], p[2], p[3]);
  return Vec3(q.x(), q.y(), q.z());
}

}  // namespace

SkinTopology compute_topology(const SkinModel& skin) {
  const auto& m = model_impl(skin);
  const int nb = static_cast<int>(m.centers.size());
  SkinTopology topo;
  int n_body = 0, n_complement = 1;
  std::vector<AlphaProbe> flat_probes;
  const std::vector<AlphaProbe>* probes = &m.alpha.probes;
  if (!m.alpha.flat) {
    topo.complex_counts = m.alpha.counts;
    topo.ball_component = m.alpha.ball_component;
    n_body = m.alpha.body_components;
    n_complement = m.alpha.complement_components;
  } else {
    DisjointSets body(static_cast<std::size_t>(nb));
    std::vector<bool> is_vertex(nb, false);  // balls that are vertices of K_0
    const FlatComplex fc = flat_complex(m);
    for (CellId c = 0; c < m.dim_begin[4]; ++c) {
      if (!fc.in_complex[c]) continue;
      const int k = m.dim(c);
      ++topo.complex_counts[k];
      if (k == 0) is_vertex[m.verts[c][0]] = true;
      if (k == 1) body.unite(m.verts[c][0], m.verts[c][1]);
    }
    topo.ball_component = label_roots(body, is_vertex, n_body);
    // Flat centres: a point off their plane (or line) by more than any radius is outside.
    double r_max = 0.0;
    for (double w : m.weights) r_max = std::max(r_max, std::sqrt(w));
    Vec3 off = Vec3::UnitZ();
    if (m.dim_begin[3] > m.dim_begin[2]) off = m.axis[m.dim_begin[2]];
    else if (m.dim_begin[2] > m.dim_begin[1]) off = m.axis[m.dim_begin[1]].unitOrthogonal();
    std::vector<RawProbe> raw;
    for (CellId c = 0; c < m.dim_begin[1]; ++c) raw.push_back({m.centers[m.verts[c][0]] + (r_max + 1.0) * off, m.verts[c][0], 0, -1});
    flat_probes = select_probes(raw, topo.ball_component);
    probes = &flat_probes;
  }
  topo.b0 = n_body;
  topo.b2 = n_complement - 1;
  const auto& cc = topo.complex_counts;
  topo.euler_characteristic = static_cast<int>(cc[0]) - static_cast<int>(cc[1]) + static_cast<int>(cc[2]) -
                              static_cast<int>(cc[3]);
  topo.b1 = topo.b0 + topo.b2 - topo.euler_characteristic;

  // One shell per adjacent (complement, body) pair; its seed is where a probe segment from the
  // complement side first meets the skin, kept when that point lies on the body component asked.
  std::map<std::pair<int, int>, std::vector<SurfaceProbe>> pairs;
  for (const AlphaProbe& p : *probes) {
    const SurfaceProbe probe{p.tetrahedron >= 0 ? orthocentre(m, m.alpha.tetrahedra[p.tetrahedron]) : p.outside, p.ball,
                             p.complement};
    if (p.first_of_ball) topo.probes.push_back(probe);
    if (p.shell_seed) pairs[{p.complement, topo.ball_component[p.ball]}].push_back(probe);
  }
  const auto box = probe_box(skin);
  for (const auto& [key, list] : pairs) {
    Shell sh;
    sh.complement_component = key.first;
    sh.body_component = key.second;
    sh.cavity = key.first != 0;
    // Prefer a crossing certified to lie on this body component; else the first crossing found.
    for (const SurfaceProbe& probe : list) {
      Vec3 x;
      CellId c;
      if (!first_crossing(skin, box, probe.outside, probe.ball, x, c)) continue;
      const bool certified = surface_point_component(skin, x, c, topo.ball_component) == key.second;
      if (sh.seed_cell < 0 || certified) {
        sh.seed = x;
        sh.seed_cell = c;
      }
      if (certified) break;
    }
    topo.shells.push_back(sh);
  }
  return topo;
}

std::vector<ShellPoint> shell_points(const SkinModel& skin, const SkinTopology& topology, const Vec3& lo,
                                     const Vec3& hi) {
  std::map<std::pair<int, int>, int> shell_of;  // (complement, body component) -> shell
  for (std::size_t i = 0; i < topology.shells.size(); ++i)
    shell_of[{topology.shells[i].complement_component, topology.shells[i].body_component}] = static_cast<int>(i);
  const auto& m = model_impl(skin);
  const auto box = probe_box(skin);
  std::vector<double> roots;
  std::vector<CellId> cells;
  std::vector<ShellPoint> out;
  for (const SurfaceProbe& probe : topology.probes) {
    const Vec3 t = skin.ball_center(static_cast<std::size_t>(probe.ball));
    if (!((t.array() >= lo.array()).all() && (t.array() < hi.array()).all())) continue;
    // Walked from the ball's centre (its own cell is a hint), not located from the outside point:
    // the first crossing from outside is the last one from the centre.
    const Vec3 centre = skin.ball_center(static_cast<std::size_t>(probe.ball));
    const Vec3 p = clip_to_box(probe.outside, centre, box);
    roots.clear();
    skin.segment_intersections(centre, p, m.ball_cell[probe.ball], roots, &cells);
    if (roots.empty()) continue;
    ShellPoint sp;
    sp.point = centre + roots.back() * (p - centre);
    sp.cell = cells.back();
    // The crossing bounds the probe's complement component and the body component it lies on.
    const int body = surface_point_component(skin, sp.point, sp.cell, topology.ball_component);
    const auto it = shell_of.find({probe.complement, body});
    if (it == shell_of.end()) continue;
    sp.shell = it->second;
    out.push_back(sp);
  }
  return out;
}

}  // namespace skinmesh::surface
