// Crossings of segments and rays with the skin: inside each mixed cell the skin is a quadric, so
// f(a + t d) is a quadratic in t whose roots are taken in closed form; the segment then hops to
// the neighbouring cell through the facet where it leaves the current one.
#include <algorithm>
#include <cmath>

#include "skin_model_impl.hpp"

namespace skinmesh::surface {

namespace {

// Roots of q2 t^2 + q1 t + q0 in [lo, hi], ascending (numerically stable form).
int quadratic_roots(double q2, double q1, double q0, double lo, double hi, double out[2]) {
  int n = 0;
  auto keep = [&](double t) {
    if (t >= lo && t <= hi) out[n++] = t;
  };
  const double scale = std::max({std::abs(q2), std::abs(q1), std::abs(q0)});
  if (scale == 0.0) return 0;
  if (std::abs(q2) <= 1e-14 * scale) {
    if (q1 != 0.0) keep(-q0 / q1);
    return n;
  }
  const double disc = q1 * q1 - 4.0 * q2 * q0;
  if (disc < 0.0) return 0;
  const double sq = std::sqrt(disc);
  const double q = -0.5 * (q1 + (q1 >= 0.0 ? sq : -sq));
  double r0 = q / q2, r1 = q != 0.0 ? q0 / q : r0;
  if (r0 > r1) std::swap(r0, r1);
  keep(r0);
  if (r1 != r0) keep(r1);
  return n;
}

}  // namespace

std::vector<double> SkinModel::segment_intersections(const Vec3& a, const Vec3& b, CellId hint,
                                                     std::vector<CellId>* cells) const {
  std::vector<double> roots;
  segment_intersections(a, b, hint, roots, cells);
  return roots;
}

void SkinModel::segment_intersections(const Vec3& a, const Vec3& b, CellId hint, std::vector<double>& roots,
                                      std::vector<CellId>* cells) const {
  const Impl& m = *impl_;
  roots.clear();
  if (cells) cells->clear();
  const Vec3 d = b - a;
  const double len = d.norm();
  if (len == 0.0) return;
  CellId cur = locate(a, hint);
  double t = 0.0;
  const double t_tol = 1e-13;  // relative parameter slack at cell boundaries
  CellId came_from = -1;
  for (int step = 0; step < 1000000; ++step) {
    // Where the segment leaves cur: the first facet it crosses outward after t.
    double t_exit = 1.0;
    CellId next = -1;
    m.for_each_facet(cur, a, [&](CellId nb, const FacetPlane& p, double side) {
      const double rate = side * p.normal.dot(d);  // growth of the violation along d
      if (rate <= 0.0 || nb == came_from) return;
      const double t_hit = (side * p.offset - side * p.normal.dot(a)) / rate;
      if (t_hit < t_exit) {
        t_exit = std::max(t_hit, t);
        next = nb;
      }
    });
    // f along the segment inside cur, in coordinates local to the entry point.
    const Vec3 x0 = a + t * d;
    const int k = m.dim(cur);
    const Vec3 v0 = x0 - m.focus[cur];
    const Vec3 v0p = m.par(cur, k, v0), dp = m.par(cur, k, d);
    const Vec3 v0q = v0 - v0p, dq = d - dp;
    const double q2 = dq.squaredNorm() - m.c_par * dp.squaredNorm();
    const double q1 = 2.0 * (v0q.dot(dq) - m.c_par * v0p.dot(dp));
    const double q0 = v0q.squaredNorm() - m.c_par * v0p.squaredNorm() - m.params.shrink * m.weight[cur];
    double r[2];
    const int nr = quadratic_roots(q2, q1, q0, -t_tol, (t_exit - t) + t_tol, r);
    for (int i = 0; i < nr; ++i) {
      const double tr = std::clamp(t + r[i], 0.0, 1.0);
      if (roots.empty() || tr - roots.back() > 1e-11) {
        roots.push_back(tr);
        if (cells) cells->push_back(cur);
      }
    }
    if (next < 0) break;
    came_from = cur;
    cur = next;
    t = t_exit;
  }
}

std::optional<double> SkinModel::ray_intersection(const Vec3& a, const Vec3& d, double t_max, CellId hint) const {
  const auto roots = segment_intersections(a, a + t_max * d, hint);
  if (roots.empty()) return std::nullopt;
  return roots.front() * t_max;
}

std::optional<Vec3> SkinModel::project_along(const Vec3& x, const Vec3& d, double max_distance, CellId* cell) const {
  const Vec3 u = d.normalized();
  const CellId cx = locate(x, cell ? *cell : -1);
  // Search both ways from x, so each walk starts at x's own cell.
  const auto fwd = segment_intersections(x, x + max_distance * u, cx);
  const auto bwd = segment_intersections(x, x - max_distance * u, cx);
  double best = HUGE_VAL;
  if (!fwd.empty()) best = fwd.front() * max_distance;
  if (!bwd.empty() && bwd.front() * max_distance < std::abs(best)) best = -bwd.front() * max_distance;
  if (!std::isfinite(best)) return std::nullopt;
  const Vec3 y = x + best * u;
  if (cell) *cell = locate(y, cx);
  return y;
}

std::optional<Vec3> SkinModel::project(const Vec3& x, double max_distance, CellId* cell) const {
  const CellId cx = locate(x, cell ? *cell : -1);
  const Vec3 g = impl_->gradient_in(cx, x);
  if (g.squaredNorm() == 0.0) return std::nullopt;
  CellId c = cx;
  auto y = project_along(x, g, max_distance, &c);
  if (y && cell) *cell = c;
  return y;
}

}  // namespace skinmesh::surface
