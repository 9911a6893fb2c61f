// SkinModel construction (regular triangulation, mixed complex arrays) and the per-cell
// quadric: value, gradient, principal curvatures and local length scale.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_sort.h>

#include "skin_model_impl.hpp"

namespace skinmesh::surface {

namespace {

using Key = std::array<int, 4>;

Key sorted_key(std::array<int, 4> k, int n) {
  std::sort(k.begin(), k.begin() + n);
  for (int i = n; i < 4; ++i) k[i] = -1;
  return k;
}

// Focus z_X (point of aff(delta_X) with equal power to all vertices) and w_X = w_a - |z - c_a|^2.
// Solved in coordinates relative to the first vertex to avoid cancellation; exactly (rationals,
// rounded once) when the double system's condition exceeds kMaxCondition (fewer than about 10
// correct digits: nearly flat simplices; nearly every simplex of a molecule stays in doubles).
// The mixed cells are built from these foci, and a wrong focus of one sliver tetrahedron moves
// its neighbours' facet planes by Angstroms, so that the cells no longer tile space (point
// location and segment crossings then answer from the wrong quadric).
void compute_focus(const std::vector<Vec3>& c, const std::vector<double>& w, const Key& v, int k,
                   Vec3& z, double& wz, Vec3& axis) {
  const Vec3& ca = c[v[0]];
  Vec3 y = Vec3::Zero();
  axis = Vec3::Zero();
  if (k == 0) {
    z = ca;
    wz = w[v[0]];
    return;
  }
  // The edge vectors are exact to rounding (a difference of doubles is correctly rounded), so
  // only the solve's conditioning decides.
  bool ill = false;
  if (k == 1) {
    const Vec3 e = c[v[1]] - ca;
    const double l2 = e.squaredNorm();
    const double t = 0.5 + (w[v[0]] - w[v[1]]) / (2.0 * l2);
    y = t * e;
    axis = e / std::sqrt(l2);
  } else if (k == 2) {
    const Vec3 e1 = c[v[1]] - ca, e2 = c[v[2]] - ca;
    Eigen::Matrix2d g;
    g << e1.dot(e1), e1.dot(e2), e1.dot(e2), e2.dot(e2);
    const Eigen::Vector2d rhs(0.5 * (e1.squaredNorm() + w[v[0]] - w[v[1]]),
                              0.5 * (e2.squaredNorm() + w[v[0]] - w[v[2]]));
    // cond(G) is at most trace^2 / det.
    const double det = e1.cross(e2).squaredNorm();
    ill = ill || !(det * kMaxCondition > std::pow(g.trace(), 2));
    const Eigen::Vector2d ab = g.fullPivLu().solve(rhs);
    y = ab[0] * e1 + ab[1] * e2;
    axis = e1.cross(e2).normalized();
  } else if (k == 3) {
    Eigen::Matrix3d m;
    Eigen::Vector3d rhs;
    for (int i = 0; i < 3; ++i) {
      const Vec3 e = c[v[i + 1]] - ca;
      m.row(i) = e.transpose();
      rhs[i] = 0.5 * (e.squaredNorm() + w[v[0]] - w[v[i + 1]]);
    }
    // cond(M) is at most |M|_F^3 / |det M|.
    ill = ill || !(std::abs(m.determinant()) * kMaxCondition > std::pow(m.norm(), 3));
    y = m.fullPivLu().solve(rhs);
  }
  if (!ill) {
    z = ca + y;
    wz = w[v[0]] - y.squaredNorm();
    return;
  }
  exact::QVec qy;
  exact::Q qw;
  exact::focus(c, w, v, k, qy, qw);
  z = exact::to_vec(exact::add(exact::qv(ca), qy));
  wz = CGAL::to_double(qw);
  if (k == 1) {
    axis = exact::to_vec(exact::sub(exact::qv(c[v[1]]), exact::qv(ca))).normalized();
  } else if (k == 2) {
    const exact::QVec e1 = exact::sub(exact::qv(c[v[1]]), exact::qv(ca)), e2 = exact::sub(exact::qv(c[v[2]]), exact::qv(ca));
    axis = exact::to_vec(exact::cross(e1, e2)).normalized();
  }
}

// The precision bound (kMaxExtentRatio in skin_model.hpp): refused before any work is done.
void check_extent(const std::vector<Vec3>& centers, const std::vector<double>& weights, double shrink) {
  double extent = 0.0, r_min = HUGE_VAL;
  std::size_t far = 0;
  Vec3 lo = Vec3::Constant(HUGE_VAL), hi = Vec3::Constant(-HUGE_VAL);
  for (std::size_t i = 0; i < centers.size(); ++i) {
    const double big_r = std::sqrt(weights[i]);
    const double e = centers[i].cwiseAbs().maxCoeff() + big_r;
    if (e > extent) {
      extent = e;
      far = i;
    }
    lo = lo.cwiseMin(centers[i] - Vec3::Constant(big_r));
    hi = hi.cwiseMax(centers[i] + Vec3::Constant(big_r));
    r_min = std::min(r_min, std::sqrt(shrink) * big_r);
  }
  if (!std::isfinite(extent) || !(extent <= kMaxExtentRatio * r_min)) {
    // Moving the molecule helps only when its own half-width is within the bound.
    const double half_width = 0.5 * (hi - lo).maxCoeff();
    const std::string advice =
        std::isfinite(half_width) && half_width <= kMaxExtentRatio * r_min
            ? "move the molecule nearer the origin"
            : "the atoms themselves are too far apart for their smallest radius wherever they are placed";
    char text[500];
    std::snprintf(text, sizeof text,
                  "the ball of atom %zu (counting the atoms with a ball from 1) reaches %.3g A from the origin, "
                  "beyond the precision bound of %.0e times the smallest sphere-patch radius (%.3g A, so %.3g A "
                  "here); %s",
                  far + 1, extent, kMaxExtentRatio, r_min, kMaxExtentRatio * r_min, advice.c_str());
    throw std::invalid_argument(text);
  }
}

}  // namespace

void exact::focus(const std::vector<Vec3>& c, const std::vector<double>& w, const std::array<int, 4>& v, int k,
                  QVec& y, Q& wx) {
  const QVec ca = qv(c[v[0]]);
  const Q wa(w[v[0]]);
  QVec e[3];
  Q rhs[3];
  for (int i = 0; i < k; ++i) {
    e[i] = sub(qv(c[v[i + 1]]), ca);
    rhs[i] = (dot(e[i], e[i]) + wa - Q(w[v[i + 1]])) / Q(2);
  }
  if (k == 1) {
    y = scaled(rhs[0] / dot(e[0], e[0]), e[0]);
  } else if (k == 2) {
    // y = al e1 + be e2 with the Gram system.
    const Q g11 = dot(e[0], e[0]), g12 = dot(e[0], e[1]), g22 = dot(e[1], e[1]);
    const Q det = g11 * g22 - g12 * g12;
    const Q al = (rhs[0] * g22 - rhs[1] * g12) / det, be = (g11 * rhs[1] - g12 * rhs[0]) / det;
    y = add(scaled(al, e[0]), scaled(be, e[1]));
  } else {
    // e_i . y = rhs_i: Cramer's rule, y = (r0 (e1 x e2) + r1 (e2 x e0) + r2 (e0 x e1)) / det.
    const QVec c12 = cross(e[1], e[2]), c20 = cross(e[2], e[0]), c01 = cross(e[0], e[1]);
    const Q det = dot(e[0], c12);
    y = scaled(Q(1) / det, add(add(scaled(rhs[0], c12), scaled(rhs[1], c20)), scaled(rhs[2], c01)));
  }
  wx = wa - dot(y, y);
}

SkinModel::SkinModel(const std::vector<Vec3>& centers, const std::vector<double>& atom_radii,
                     const SkinParameters& params)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (!(params.shrink > 0.0 && params.shrink < 1.0))
    throw std::invalid_argument("shrink factor must satisfy 0 < s < 1, got " + std::to_string(params.shrink));
  if (!(params.probe >= 0.0) || !std::isfinite(params.probe))
    throw std::invalid_argument("probe radius must be >= 0, got " + std::to_string(params.probe));
  if (centers.size() != atom_radii.size())
    throw std::invalid_argument("centers and radii differ in length");
  m.params = params;
  m.c_par = params.shrink / (1.0 - params.shrink);

  m.atom_to_ball.assign(centers.size(), -1);
  for (std::size_t i = 0; i < centers.size(); ++i) {
    const double r = atom_radii[i];
    if (!std::isfinite(r) || r < 0.0 || !centers[i].allFinite())
      throw std::invalid_argument("atom " + std::to_string(i) + " has a non-finite centre or a negative radius");
    const double rr = r + params.probe;
    if (rr <= 0.0) {
      ++m.dropped;  // radius 0 and probe 0: no ball
      continue;
    }
    m.atom_to_ball[i] = static_cast<int>(m.centers.size());
    m.centers.push_back(centers[i]);
    m.weights.push_back(2.0 * rr * rr);  // R = sqrt(2)(r + probe)
  }
  const int nb = static_cast<int>(m.centers.size());
  if (nb == 0) throw std::invalid_argument("no balls: every atom has radius 0 and the probe is 0");
  check_extent(m.centers, m.weights, params.shrink);

  // The arrays of the mixed complex, and K_0 from a triangulation of its own: both are serial
  // passes over a regular triangulation, so the two run side by side.
  tbb::parallel_invoke([&m] { m.build_complex(); }, [&m] { m.alpha = alpha_complex(m.centers, m.weights); });
}

void SkinModel::Impl::build_complex() {
  Impl& m = *this;
  const int nb = static_cast<int>(m.centers.size());
  // Regular triangulation of the weighted centres, balls tagged with their index.
  std::vector<std::pair<cgal::Weighted_point, int>> pts;
  pts.reserve(nb);
  for (int i = 0; i < nb; ++i)
    pts.emplace_back(cgal::Weighted_point(cgal::Bare_point(m.centers[i].x(), m.centers[i].y(), m.centers[i].z()),
                                          m.weights[i]), i);
  cgal::RT rt;
  rt.insert(pts.begin(), pts.end());
  pts = {};

  // Enumerate the finite simplices as sorted ball-index keys.
  std::array<std::vector<Key>, 4> keys;
  m.ball_cell.assign(nb, -1);
  for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end(); ++v)
    keys[0].push_back({v->info(), -1, -1, -1});
  const int rtdim = rt.dimension();
  if (rtdim >= 1)
    for (auto e = rt.finite_edges_begin(); e != rt.finite_edges_end(); ++e)
      keys[1].push_back(sorted_key({e->first->vertex(e->second)->info(), e->first->vertex(e->third)->info(), -1, -1}, 2));
  if (rtdim >= 2)
    for (auto f = rt.finite_facets_begin(); f != rt.finite_facets_end(); ++f) {
      Key k{-1, -1, -1, -1};
      int n = 0;
      for (int i = 0; i < 4; ++i)
        if (i != f->second && (rtdim == 3 || i < 3)) k[n++] = f->first->vertex(i)->info();
      keys[2].push_back(sorted_key(k, 3));
    }
  if (rtdim == 3)
    for (auto c = rt.finite_cells_begin(); c != rt.finite_cells_end(); ++c)
      keys[3].push_back(sorted_key({c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info()}, 4));
  for (auto& ks : keys) tbb::parallel_sort(ks.begin(), ks.end());  // distinct keys: one order on any count

  m.dim_begin[0] = 0;
  for (int k = 0; k < 4; ++k) m.dim_begin[k + 1] = m.dim_begin[k] + static_cast<CellId>(keys[k].size());
  const CellId n = m.dim_begin[4];
  m.verts.resize(n);
  m.focus.resize(n);
  m.weight.resize(n);
  m.axis.resize(n);
  m.down.assign(n, {-1, -1, -1, -1});
  // Each cell's focus depends on its own key only: computed in parallel, the same on any count.
  for (int k = 0; k < 4; ++k)
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, keys[k].size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const CellId c = m.dim_begin[k] + static_cast<CellId>(i);
        m.verts[c] = keys[k][i];
        compute_focus(m.centers, m.weights, keys[k][i], k, m.focus[c], m.weight[c], m.axis[c]);
      }
    });
  for (CellId c = 0; c < m.dim_begin[1]; ++c) m.ball_cell[m.verts[c][0]] = c;
  m.hidden = static_cast<std::size_t>(nb) - keys[0].size();

  auto find = [&](int k, const Key& key) -> CellId {
    auto it = std::lower_bound(keys[k].begin(), keys[k].end(), key);
    return m.dim_begin[k] + static_cast<CellId>(it - keys[k].begin());
  };
  // Faces (down) from each simplex's sub-keys, in parallel; cofaces (up, CSR) from those.
  for (int k = 1; k < 4; ++k)
    tbb::parallel_for(tbb::blocked_range<CellId>(m.dim_begin[k], m.dim_begin[k + 1], 4096),
                      [&](const tbb::blocked_range<CellId>& r) {
                        for (CellId c = r.begin(); c != r.end(); ++c)
                          for (int i = 0; i <= k; ++i) {
                            Key f{-1, -1, -1, -1};
                            int nf = 0;
                            for (int j = 0; j <= k; ++j)
                              if (j != i) f[nf++] = m.verts[c][j];
                            m.down[c][i] = k == 1 ? m.ball_cell[f[0]] : find(k - 1, f);
                          }
                      });
  std::vector<int> up_count(n + 1, 0);
  for (int k = 1; k < 4; ++k)
    for (CellId c = m.dim_begin[k]; c < m.dim_begin[k + 1]; ++c)
      for (int i = 0; i <= k; ++i) ++up_count[m.down[c][i] + 1];
  m.up_begin.assign(n + 1, 0);
  for (CellId c = 0; c < n; ++c) m.up_begin[c + 1] = m.up_begin[c] + up_count[c + 1];
  m.up_cell.resize(m.up_begin[n]);
  m.up_vertex.resize(m.up_begin[n]);
  std::vector<int> fill(m.up_begin.begin(), m.up_begin.end() - 1);
  for (int k = 1; k < 4; ++k)
    for (CellId c = m.dim_begin[k]; c < m.dim_begin[k + 1]; ++c)
      for (int i = 0; i <= k; ++i) {
        const int slot = fill[m.down[c][i]]++;
        m.up_cell[slot] = c;
        m.up_vertex[slot] = m.verts[c][i];
      }
  m.build_facets();
  m.build_ball_grid();
}

SkinModel::~SkinModel() = default;
SkinModel::SkinModel(SkinModel&&) noexcept = default;
SkinModel& SkinModel::operator=(SkinModel&&) noexcept = default;

const SkinParameters& SkinModel::parameters() const { return impl_->params; }
std::size_t SkinModel::num_balls() const { return impl_->centers.size(); }
std::size_t SkinModel::dropped_atoms() const { return impl_->dropped; }
std::size_t SkinModel::hidden_balls() const { return impl_->hidden; }
Vec3 SkinModel::ball_center(std::size_t i) const { return impl_->centers.at(i); }
double SkinModel::ball_radius(std::size_t i) const { return std::sqrt(impl_->weights.at(i)); }
const std::vector<int>& SkinModel::atom_to_ball() const { return impl_->atom_to_ball; }
std::size_t SkinModel::num_cells(int dim) const {
  return static_cast<std::size_t>(impl_->dim_begin.at(dim + 1) - impl_->dim_begin.at(dim));
}
std::size_t SkinModel::num_cells() const { return static_cast<std::size_t>(impl_->dim_begin[4]); }
int SkinModel::cell_dimension(CellId c) const { return impl_->dim(c); }
std::array<int, 4> SkinModel::cell_vertices(CellId c) const { return impl_->verts.at(c); }
Vec3 SkinModel::cell_focus(CellId c) const { return impl_->focus.at(c); }
double SkinModel::cell_weight(CellId c) const { return impl_->weight.at(c); }

std::array<Vec3, 2> SkinModel::bounding_box() const {
  Vec3 lo = Vec3::Constant(HUGE_VAL), hi = Vec3::Constant(-HUGE_VAL);
  for (std::size_t i = 0; i < impl_->centers.size(); ++i) {
    const double r = std::sqrt(impl_->weights[i]);
    lo = lo.cwiseMin(impl_->centers[i] - Vec3::Constant(r));
    hi = hi.cwiseMax(impl_->centers[i] + Vec3::Constant(r));
  }
  return {lo, hi};
}

double SkinModel::Impl::value_in(CellId c, const Vec3& x) const {
  const Vec3 v = x - focus[c];
  const Vec3 up = par(c, dim(c), v);
  return (v - up).squaredNorm() - c_par * up.squaredNorm() - params.shrink * weight[c];
}

Vec3 SkinModel::Impl::gradient_in(CellId c, const Vec3& x) const {
  const Vec3 v = x - focus[c];
  const Vec3 up = par(c, dim(c), v);
  return 2.0 * ((v - up) - c_par * up);
}

double SkinModel::value(const Vec3& x, CellId cell) const {
  return impl_->value_in(cell < 0 ? locate(x) : cell, x);
}

Vec3 SkinModel::gradient(const Vec3& x, CellId cell) const {
  return impl_->gradient_in(cell < 0 ? locate(x) : cell, x);
}

Vec3 SkinModel::normal(const Vec3& x, CellId cell) const { return gradient(x, cell).normalized(); }

std::array<double, 2> SkinModel::principal_curvatures(const Vec3& x, CellId cell) const {
  const Impl& m = *impl_;
  const CellId c = cell < 0 ? locate(x) : cell;
  const Vec3 g = m.gradient_in(c, x);
  const double gn = g.norm();
  const Vec3 n = g / gn;
  // Tangent basis of the level set; the Hessian of f is 2 (P_perp - c P_par), constant per cell.
  const Vec3 t1 = (std::abs(n.x()) < 0.6 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
  const Vec3 t2 = n.cross(t1);
  const int k = m.dim(c);
  auto hess = [&](const Vec3& a, const Vec3& b) {
    const Vec3 pa = m.par(c, k, a);
    return 2.0 * ((a - pa).dot(b) - m.c_par * pa.dot(b));
  };
  const double a11 = hess(t1, t1) / gn, a12 = hess(t1, t2) / gn, a22 = hess(t2, t2) / gn;
  const double mean = 0.5 * (a11 + a22);
  const double dev = std::sqrt(0.25 * (a11 - a22) * (a11 - a22) + a12 * a12);
  return {mean + dev, mean - dev};
}

double SkinModel::local_length_scale(const Vec3& x, CellId cell) const {
  const auto k = principal_curvatures(x, cell);
  return 1.0 / std::max(std::abs(k[0]), std::abs(k[1]));
}

}  // namespace skinmesh::surface
