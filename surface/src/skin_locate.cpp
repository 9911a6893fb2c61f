// Point location in the mixed complex: a walk from cell to cell across violated facets.
// Each facet is the plane aff((1-s) delta_X + s nu_Y) between mu_X and mu_Y, Y = X + v; its
// normal is the part of (c_v - c_a) orthogonal to lin(delta_X), and it passes through
// (1-s) z_X + s z_Y. It is computed once and read from both cells, so the walk never sees a
// point on both sides of one facet.
#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "skin_model_impl.hpp"

namespace skinmesh::surface {

FacetPlane SkinModel::Impl::facet_plane(CellId x, CellId y, int v) const {
  const int k = dim(x);
  const Vec3& ca = centers[verts[x][0]];
  const Vec3 e = centers[v] - ca;
  Vec3 n = e - par(x, k, e);
  if (k == 2) {
    // n is +-axis: the side of the triangle's plane that v lies on, an orientation predicate
    // decided exactly. Rounding flips it when v is nearly in that plane (a sliver tetrahedron of
    // nearly coplanar centres), and a flipped facet puts the triangle's cell on the wrong side.
    const auto p = [&](int i) { return cgal::Bare_point(centers[i].x(), centers[i].y(), centers[i].z()); };
    const auto o = CGAL::orientation(p(verts[x][0]), p(verts[x][1]), p(verts[x][2]), p(v));
    n = o == CGAL::POSITIVE ? axis[x] : Vec3(-axis[x]);
  } else if (k == 1 && !(n.norm() * kMaxCondition > e.norm())) {
    // v nearly on the edge's line: the perpendicular part (|E|^2 e - (e.E) E, E the edge) in
    // rationals, rounded once.
    const exact::QVec qe = exact::sub(exact::qv(centers[v]), exact::qv(ca));
    const exact::QVec qE = exact::sub(exact::qv(centers[verts[x][1]]), exact::qv(ca));
    n = exact::to_vec(exact::sub(exact::scaled(exact::dot(qE, qE), qe), exact::scaled(exact::dot(qe, qE), qE)));
  }
  const double s = params.shrink;
  const Vec3 p0 = (1.0 - s) * focus[x] + s * focus[y];
  const double nn = n.norm();
  const Vec3 u = nn > 0.0 ? Vec3(n / nn) : Vec3::Zero();
  return {u, u.dot(p0)};
}

void SkinModel::Impl::build_facets() {
  const CellId n = dim_begin[4];
  plane_offset.resize(up_cell.size());
  const int edge_pairs = up_begin[dim_begin[1]], tri_pairs = up_begin[dim_begin[2]];
  edge_pair_normal.resize(static_cast<std::size_t>(tri_pairs - edge_pairs));
  tri_pair_flipped.resize(static_cast<std::size_t>(up_begin[dim_begin[3]] - tri_pairs));
  down_pair.assign(n, {-1, -1, -1, -1});
  // Every pair is written by its lower cell only, and every (y, i) slot by the one face it names:
  // the loop runs in parallel and gives the same arrays on any thread count.
  tbb::parallel_for(tbb::blocked_range<CellId>(0, n, 4096), [&](const tbb::blocked_range<CellId>& r) {
    for (CellId x = r.begin(); x != r.end(); ++x)
      for (int j = up_begin[x]; j < up_begin[x + 1]; ++j) {
        const CellId y = up_cell[j];
        const FacetPlane p = facet_plane(x, y, up_vertex[j]);
        plane_offset[j] = p.offset;
        if (x >= dim_begin[1] && x < dim_begin[2]) edge_pair_normal[j - edge_pairs] = p.normal;
        if (x >= dim_begin[2]) tri_pair_flipped[j - tri_pairs] = p.normal.dot(axis[x]) < 0.0;
        // x omits exactly one vertex of y: that vertex's slot names the pair from y's side.
        for (int i = 0; i < 4; ++i)
          if (down[y][i] == x) down_pair[y][i] = j;
      }
  });
}

void SkinModel::Impl::build_ball_grid() {
  // Cells about as wide as the largest ball's radius: a few centres each.
  for (double w : weights) max_weight = std::max(max_weight, w);
  ball_grid.reset(std::max(0.5 * std::sqrt(max_weight), 1e-3));
  ball_lo = Vec3::Constant(HUGE_VAL);
  ball_hi = Vec3::Constant(-HUGE_VAL);
  for (CellId c = 0; c < dim_begin[1]; ++c) {
    const Vec3& p = centers[static_cast<std::size_t>(verts[c][0])];
    ball_grid.insert(verts[c][0], p);
    ball_lo = ball_lo.cwiseMin(p);
    ball_hi = ball_hi.cwiseMax(p);
  }
}

CellId SkinModel::Impl::start_cell(const Vec3& x) const {
  // The least power distance among the balls found; ties to the lower index.
  int best = -1;
  double best_power = HUGE_VAL;
  const auto consider = [&](int i) {
    const double pw = (x - centers[static_cast<std::size_t>(i)]).squaredNorm() - weights[static_cast<std::size_t>(i)];
    if (pw < best_power || (pw == best_power && i < best)) {
      best_power = pw;
      best = i;
    }
    return false;
  };
  const double h = ball_grid.cell_width();
  const Vec3 gap = (ball_lo - x).cwiseMax(x - ball_hi).cwiseMax(0.0);
  if (x.allFinite() && gap.maxCoeff() <= 4.0 * h) {
    // Some ball near x first, then every ball that could be nearer in power:
    // |x - c|^2 <= best + w_max.
    for (double reach = 0.0; best < 0 && reach <= 8.0 * h; reach = reach == 0.0 ? h : 2.0 * reach)
      ball_grid.visit(x, gap.norm() + reach, consider);
    if (best >= 0) ball_grid.visit(x, std::sqrt(std::max(0.0, best_power + max_weight)), consider);
  }
  // Far from every centre (or not a point): a scan, rarely needed.
  if (best < 0)
    for (CellId c = 0; c < dim_begin[1]; ++c) consider(verts[c][0]);
  return ball_cell[static_cast<std::size_t>(best)];
}

CellId SkinModel::Impl::walk(const Vec3& x, CellId start) const {
  // Cross the most violated facet (largest distance beyond it). A walk in a cell complex can in
  // principle cycle, so after many steps the choice becomes pseudo-random (fixed seed: the walk
  // stays deterministic), and the best cell seen is returned if nothing converges.
  CellId cur = start;
  CellId best = start;
  double best_violation = HUGE_VAL;
  std::uint64_t rng = 0x9E3779B97F4A7C15ull;
  constexpr int kGreedySteps = 200, kMaxSteps = 20000;
  for (int step = 0; step < kMaxSteps; ++step) {
    CellId next = -1;
    double worst = 0.0;
    int n_violated = 0;
    CellId pick = -1;
    std::uint64_t pick_draw = 0;
    for_each_facet(cur, x, [&](CellId nb, const FacetPlane& p, double side) {
      const double d = side * (p.normal.dot(x) - p.offset);
      if (d <= 0.0) return;
      ++n_violated;
      if (d > worst) {
        worst = d;
        next = nb;
      }
      rng = rng * 6364136223846793005ull + 1442695040888963407ull;
      if (pick < 0 || (rng >> 33) > pick_draw) {
        pick = nb;
        pick_draw = rng >> 33;
      }
    });
    if (n_violated == 0) return cur;
    if (worst < best_violation) {
      best_violation = worst;
      best = cur;
    }
    cur = step < kGreedySteps ? next : pick;
  }
  return best;
}

CellId SkinModel::locate(const Vec3& x, CellId hint) const {
  const Impl& m = *impl_;
  const CellId start = (hint >= 0 && hint < m.dim_begin[4]) ? hint : m.start_cell(x);
  return m.walk(x, start);
}

bool SkinModel::cell_contains(CellId c, const Vec3& x, double tol) const {
  bool inside = true;
  impl_->for_each_facet(c, x, [&](CellId, const FacetPlane& p, double side) {
    if (side * (p.normal.dot(x) - p.offset) > tol) inside = false;
  });
  return inside;
}

}  // namespace skinmesh::surface
