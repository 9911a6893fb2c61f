// Tests of the molecular skin surface model (SkinModel).
//
// Independent references used here:
//  * the definition of the skin: with the skin balls b_i (centre z_i, weight w_i = R_i^2), the skin
//    function is  F(x) = min over b in conv(B) of  |x - z_b|^2 - s w_b,  a convex minimisation over
//    the barycentric coordinates of the balls (see ref_value below; it is exact, by enumeration of
//    the faces of the simplex of coordinates). In the mixed cell of simplex X it equals the quadric
//    |u_perp|^2 - s/(1-s)|u_par|^2 - s w_X of the header; its gradient is 2 (x - z_b*).
//  * finite differences of f (a quadric inside a mixed cell, so central differences are exact up to
//    rounding for any step) for normals and principal curvatures;
//  * dense sampling of the sign of f for segment crossings;
//  * closed forms for one ball and for the local length scale per patch type.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "skinmesh/surface/skin_model.hpp"
#include "test_atoms.hpp"

using skinmesh::surface::CellId;
using skinmesh::surface::SkinModel;
using skinmesh::surface::SkinParameters;
using skinmesh::surface::Vec3;

namespace {

const std::string kMoleculeDir = std::string(SKINMESH_SHARED_DIR) + "/data/molecules/";
constexpr double kSqrt2 = 1.41421356237309504880;

using skinmesh_test::Atoms;
using skinmesh_test::read_pqr;

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  for (;;) {
    Vec3 v(g(rng), g(rng), g(rng));
    const double n = v.norm();
    if (n > 1e-6) return v / n;
  }
}

double uniform(std::mt19937_64& rng, double a, double b) {
  return std::uniform_real_distribution<double>(a, b)(rng);
}

Vec3 random_in_box(std::mt19937_64& rng, const Vec3& lo, const Vec3& hi) {
  return Vec3(uniform(rng, lo.x(), hi.x()), uniform(rng, lo.y(), hi.y()), uniform(rng, lo.z(), hi.z()));
}

// ---------------------------------------------------------------------------------------------
// Independent reference: the skin function as a convex minimisation over conv(B).
// With the origin moved to x, |x - z_b|^2 - s w_b = (1-s)|sum l_i z'_i|^2 + s sum l_i pi_i(x),
// z'_i = z_i - x, pi_i(x) = |x - z_i|^2 - w_i, over barycentric l. Convex in l, so the minimum over
// the simplex is the smallest value among the stationary points of the faces whose coordinates
// are all >= 0. Faces of up to 4 affinely independent balls suffice (the optimum lies on the lower
// hull of the lifted points, a regular-triangulation simplex).
struct RefBall {
  Vec3 z;
  double w;
};

struct RefResult {
  double value = 0;
  Vec3 zb = Vec3::Zero();  // centre of the minimising ball (gradient = 2 (x - zb))
  std::vector<int> support;
};

RefResult ref_value(const std::vector<RefBall>& balls, double s, const Vec3& x) {
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 5, 5>;
  using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 5, 1>;
  const int n = static_cast<int>(balls.size());
  RefResult best;
  best.value = std::numeric_limits<double>::infinity();
  std::vector<Vec3> zr(n);
  std::vector<double> pw(n);
  for (int i = 0; i < n; ++i) {
    zr[i] = balls[i].z - x;
    pw[i] = zr[i].squaredNorm() - balls[i].w;
  }
  int subset[4];
  std::function<void(int, int)> rec = [&](int start, int k) {
    if (k > 0) {
      Mat A = Mat::Zero(k + 1, k + 1);
      VecN rhs(k + 1);
      for (int a = 0; a < k; ++a) {
        for (int b = 0; b < k; ++b) A(a, b) = 2.0 * (1.0 - s) * zr[subset[a]].dot(zr[subset[b]]);
        A(a, k) = A(k, a) = 1.0;
        rhs(a) = -s * pw[subset[a]];
      }
      rhs(k) = 1.0;
      Eigen::FullPivLU<Mat> lu(A);
      lu.setThreshold(1e-11);
      if (lu.isInvertible()) {
        const VecN sol = lu.solve(rhs);
        double res = 0, rn = 1.0;
        for (int a = 0; a <= k; ++a) {
          double r = -rhs(a);
          for (int b = 0; b <= k; ++b) r += A(a, b) * sol(b);
          res = std::max(res, std::abs(r));
          rn = std::max(rn, std::abs(rhs(a)));
        }
        bool feasible = res < 1e-8 * rn;
        Vec3 zb = Vec3::Zero();
        double lin = 0;
        for (int a = 0; a < k && feasible; ++a) {
          if (sol(a) < -1e-12) feasible = false;
          zb += sol(a) * zr[subset[a]];
          lin += sol(a) * pw[subset[a]];
        }
        if (feasible) {
          const double val = (1.0 - s) * zb.squaredNorm() + s * lin;
          if (val < best.value) {
            best.value = val;
            best.zb = zb + x;
            best.support.assign(subset, subset + k);
          }
        }
      }
    }
    if (k == 4) return;
    for (int i = start; i < n; ++i) {
      subset[k] = i;
      rec(i + 1, k + 1);
    }
  };
  rec(0, 0);
  return best;
}

std::vector<RefBall> ref_balls(const Atoms& atoms, double probe) {
  std::vector<RefBall> out;
  for (std::size_t i = 0; i < atoms.centers.size(); ++i) {
    const double R = kSqrt2 * (atoms.radii[i] + probe);
    if (R > 0) out.push_back({atoms.centers[i], R * R});
  }
  return out;
}

// Orthocentre (focus) and weight of the simplex of weighted points p with weights w:
// z in aff(p) with equal power to all, weight w_0 - |z - p_0|^2.
void orthocentre(const std::vector<Vec3>& p, const std::vector<double>& w, Vec3& z, double& wz) {
  const int k = static_cast<int>(p.size()) - 1;
  if (k == 0) {
    z = p[0];
    wz = w[0];
    return;
  }
  Eigen::MatrixXd E(3, k);
  Eigen::VectorXd b(k);
  for (int j = 1; j <= k; ++j) {
    E.col(j - 1) = p[j] - p[0];
    b(j - 1) = 0.5 * ((p[j] - p[0]).squaredNorm() - w[j] + w[0]);
  }
  const Eigen::VectorXd a = (E.transpose() * E).fullPivLu().solve(b);
  z = p[0] + E * a;
  wz = w[0] - (z - p[0]).squaredNorm();
}

// ---------------------------------------------------------------------------------------------
// Configurations. Radii below are r + probe; R = sqrt(2)(r + probe).
struct Config {
  std::string name;
  Atoms atoms;
  double probe = 0.0;
  std::vector<Vec3> interior_origins;  // points of holes from which rays find concave patches
};

Config config_one_ball() {
  Config c;
  c.name = "one_ball";
  c.atoms.centers = {Vec3(0.3, -1.2, 2.5)};
  c.atoms.radii = {1.7};
  c.probe = 0.4;
  return c;
}

// Two overlapping balls of different radii: two sphere patches and a neck (edge hyperboloid).
Config config_two_balls() {
  Config c;
  c.name = "two_balls";
  c.atoms.centers = {Vec3(0, 0, 0), Vec3(2.9, 0.3, -0.2)};
  c.atoms.radii = {1.5, 1.3};
  c.probe = 0.0;
  return c;
}

// Three balls whose triangle is in the alpha complex (w_X > 0): triangle caps.
Config config_three_filled() {
  Config c;
  c.name = "three_filled";
  c.atoms.centers = {Vec3(0, 0, 0), Vec3(3.0, 0.2, 0.0), Vec3(1.2, 2.8, 0.1)};
  c.atoms.radii = {1.5, 1.45, 1.55};
  c.probe = 0.0;
  return c;
}

// Three balls overlapping pairwise around a hole (triangle w_X < 0): one-sheet triangle hyperboloid.
Config config_three_ring() {
  Config c;
  c.name = "three_ring";
  c.atoms.centers = {Vec3(0, 0, 0), Vec3(3.0, 0.0, 0.0), Vec3(1.5, 2.6, 0.0)};
  c.atoms.radii = {0.74, 0.74, 0.74};
  c.probe = 0.4;  // r + probe = 1.14, R^2 = 2.5992: edges w = 0.35 > 0, triangle w ~ -0.40 < 0
  return c;
}

// Four balls at the vertices of an irregular tetrahedron: every edge and triangle is filled
// (w > 0), the tetrahedron is not (w_tet ~ -0.33): a concave sphere patch around z_tet.
Config config_tetra_hole() {
  Config c;
  c.name = "tetra_hole";
  c.atoms.centers = {Vec3(0, 0, 0), Vec3(3.1, 0.1, -0.05), Vec3(1.4, 2.7, 0.1), Vec3(1.6, 0.9, 2.5)};
  c.probe = 0.3;
  c.atoms.radii = {1.25 - 0.3, 1.32 - 0.3, 1.22 - 0.3, 1.28 - 0.3};
  return c;
}

// A generic random cluster of 7 balls.
Config config_cluster() {
  Config c;
  c.name = "cluster7";
  std::mt19937_64 rng(12345);
  for (int i = 0; i < 7; ++i) {
    c.atoms.centers.push_back(random_in_box(rng, Vec3(0, 0, 0), Vec3(4.5, 4.0, 3.5)));
    c.atoms.radii.push_back(uniform(rng, 0.9, 1.5));
  }
  c.probe = 0.2;
  return c;
}

// Degenerate inputs: collinear balls (a 1-dimensional regular triangulation) and a planar regular
// hexagon (2-dimensional, all centres cocircular) around a hole.
Config config_collinear() {
  Config c;
  c.name = "collinear3";
  c.atoms.centers = {Vec3(0, 0, 0), Vec3(2.5, 0, 0), Vec3(5.2, 0, 0)};
  c.atoms.radii = {1.4, 1.3, 1.5};
  c.probe = 0.0;
  return c;
}

Config config_hexagon() {
  Config c;
  c.name = "hexagon";
  for (int i = 0; i < 6; ++i)
    c.atoms.centers.emplace_back(3.0 * std::cos(i * M_PI / 3), 3.0 * std::sin(i * M_PI / 3), 0.0);
  c.atoms.radii.assign(6, 1.3);
  c.probe = 0.0;
  return c;
}

Config config_gly() {
  Config c;
  c.name = "gly";
  c.atoms = read_pqr(kMoleculeDir + "gly.pqr");
  c.probe = 0.0;
  return c;
}

void set_tetra_origin(Config& c) {
  std::vector<Vec3> p = c.atoms.centers;
  std::vector<double> w;
  for (double r : c.atoms.radii) w.push_back(2.0 * (r + c.probe) * (r + c.probe));
  Vec3 z;
  double wz;
  orthocentre(p, w, z, wz);
  c.interior_origins = {z};
}

SkinModel make_model(const Config& c, double s) {
  SkinParameters prm;
  prm.probe = c.probe;
  prm.shrink = s;
  return SkinModel(c.atoms.centers, c.atoms.radii, prm);
}

// ---------------------------------------------------------------------------------------------
// Skin points found independently of the model's intersection code: sample the sign of value()
// along a segment, bisect every sign change to ~1e-15 relative.
struct SkinPoint {
  Vec3 x;
  CellId cell;
  int dim;
};

std::vector<Vec3> my_crossings(const SkinModel& m, const Vec3& a, const Vec3& b, int nsamples) {
  std::vector<Vec3> out;
  Vec3 prev = a;
  double fprev = m.value(a);
  for (int k = 1; k <= nsamples; ++k) {
    const Vec3 cur = a + (b - a) * (static_cast<double>(k) / nsamples);
    const double fcur = m.value(cur);
    if ((fprev < 0) != (fcur < 0)) {
      Vec3 lo = prev, hi = cur;  // sign(lo) = sign(fprev)
      const bool lo_neg = fprev < 0;
      for (int it = 0; it < 200 && (hi - lo).norm() > 1e-14 * (1.0 + lo.norm()); ++it) {
        const Vec3 mid = 0.5 * (lo + hi);
        if ((m.value(mid) < 0) == lo_neg) lo = mid; else hi = mid;
      }
      out.push_back(0.5 * (lo + hi));
    }
    prev = cur;
    fprev = fcur;
  }
  return out;
}

std::vector<SkinPoint> sample_skin(const SkinModel& m, const Config& c, int nrays, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const auto bb = m.bounding_box();
  const Vec3 mid = 0.5 * (bb[0] + bb[1]);
  const double ext = (bb[1] - bb[0]).norm();
  std::vector<SkinPoint> pts;
  auto add = [&](const Vec3& a, const Vec3& b, int ns) {
    for (const Vec3& x : my_crossings(m, a, b, ns)) {
      const CellId cell = m.locate(x);
      pts.push_back({x, cell, m.cell_dimension(cell)});
    }
  };
  for (int i = 0; i < nrays; ++i) {
    const Vec3 p = mid + 0.35 * ext * uniform(rng, 0.0, 1.0) * random_unit(rng);
    const Vec3 d = random_unit(rng);
    add(p - ext * d, p + ext * d, 600);
  }
  for (const Vec3& o : c.interior_origins) {
    for (int i = 0; i < nrays / 2; ++i) add(o, o + 2.0 * random_unit(rng), 300);
  }
  return pts;
}

// ---------------------------------------------------------------------------------------------
// Finite differences of a function g at x (central; exact for quadratics up to rounding).
struct Derivs {
  Vec3 g;
  Eigen::Matrix3d H;
};

Derivs fd_derivs(const std::function<double(const Vec3&)>& f, const Vec3& x, double h) {
  Derivs d;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const double f0 = f(x);
  for (int i = 0; i < 3; ++i) {
    const Vec3 ei = I.col(i) * h;
    const double fp = f(x + ei), fm = f(x - ei);
    d.g(i) = (fp - fm) / (2 * h);
    d.H(i, i) = (fp - 2 * f0 + fm) / (h * h);
    for (int j = 0; j < i; ++j) {
      const Vec3 ej = I.col(j) * h;
      const double v = (f(x + ei + ej) - f(x + ei - ej) - f(x - ei + ej) + f(x - ei - ej)) / (4 * h * h);
      d.H(i, j) = d.H(j, i) = v;
    }
  }
  return d;
}

// Principal curvatures (k1 >= k2) of the level set through x, signed positive where the body
// {f < 0} is convex: eigenvalues of the shape operator P H P / |g| on the tangent plane.
std::array<double, 2> curvatures_from(const Derivs& d) {
  const Vec3 n = d.g.normalized();
  Vec3 t1 = n.unitOrthogonal();
  Vec3 t2 = n.cross(t1);
  Eigen::Matrix2d M;
  M(0, 0) = t1.dot(d.H * t1);
  M(0, 1) = M(1, 0) = 0.5 * (t1.dot(d.H * t2) + t2.dot(d.H * t1));
  M(1, 1) = t2.dot(d.H * t2);
  M /= d.g.norm();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(M);
  const auto ev = es.eigenvalues();
  return {std::max(ev(0), ev(1)), std::min(ev(0), ev(1))};
}

bool stencil_inside(const SkinModel& m, CellId c, const Vec3& x, double h) {
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k)
        if (!m.cell_contains(c, x + h * Vec3(i, j, k), 0.0)) return false;
  return true;
}

double distance_estimate(const SkinModel& m, const Vec3& x) {
  const CellId c = m.locate(x);
  return std::abs(m.value(x, c)) / std::max(1e-300, m.gradient(x, c).norm());
}

std::vector<Config> small_configs() {
  std::vector<Config> v = {config_one_ball(),   config_two_balls(), config_three_filled(),
                           config_three_ring(), config_tetra_hole(), config_cluster(),
                           config_collinear(),  config_hexagon()};
  set_tetra_origin(v[4]);
  return v;
}

const double kShrinks[] = {0.3, 0.5, 0.7};

}  // namespace

// =============================================================================================
// Parameters and construction
// =============================================================================================

TEST(SkinModelParameters, InvalidParametersThrow) {
  const std::vector<Vec3> c = {Vec3(0, 0, 0), Vec3(2, 0, 0)};
  const std::vector<double> r = {1.5, 1.5};
  for (double s : {0.0, -0.2, 1.0, 1.5}) {
    SkinParameters p;
    p.shrink = s;
    EXPECT_THROW({ SkinModel tmp(c, r, p); }, std::invalid_argument) << "shrink " << s;
  }
  {
    SkinParameters p;
    p.probe = -0.1;
    EXPECT_THROW({ SkinModel tmp(c, r, p); }, std::invalid_argument);
  }
  EXPECT_THROW({ SkinModel tmp(std::vector<Vec3>{}, std::vector<double>{}, SkinParameters{}); },
               std::invalid_argument);
  {
    // only radius-0 atoms with probe 0: no balls at all
    SkinParameters p;
    p.probe = 0.0;
    EXPECT_THROW({ SkinModel tmp(c, std::vector<double>{0.0, 0.0}, p); }, std::invalid_argument);
  }
  // valid extremes do not throw
  {
    SkinParameters p;
    p.shrink = 0.01;
    EXPECT_NO_THROW({ SkinModel tmp(c, r, p); });
    p.shrink = 0.99;
    EXPECT_NO_THROW({ SkinModel tmp(c, r, p); });
  }
}

TEST(SkinModelParameters, ZeroRadiusAtomWithoutProbeIsDropped) {
  const std::vector<Vec3> c = {Vec3(0, 0, 0), Vec3(5, 0, 0), Vec3(0, 4, 0)};
  const std::vector<double> r = {1.5, 0.0, 1.2};
  SkinParameters p;
  p.probe = 0.0;
  SkinModel m(c, r, p);
  EXPECT_EQ(m.dropped_atoms(), 1u);
  EXPECT_EQ(m.num_balls(), 2u);
  ASSERT_EQ(m.atom_to_ball().size(), 3u);
  EXPECT_EQ(m.atom_to_ball()[1], -1);
  EXPECT_GE(m.atom_to_ball()[0], 0);
  EXPECT_GE(m.atom_to_ball()[2], 0);
  EXPECT_NE(m.atom_to_ball()[0], m.atom_to_ball()[2]);
  for (int a : {0, 2}) {
    const int b = m.atom_to_ball()[a];
    EXPECT_LT((m.ball_center(b) - c[a]).norm(), 1e-15);
    EXPECT_NEAR(m.ball_radius(b), kSqrt2 * r[a], 1e-14);
  }
  // with a probe the radius-0 atom has a ball of radius sqrt(2) probe
  p.probe = 1.4;
  SkinModel m2(c, r, p);
  EXPECT_EQ(m2.dropped_atoms(), 0u);
  EXPECT_EQ(m2.num_balls(), 3u);
  const int b1 = m2.atom_to_ball()[1];
  ASSERT_GE(b1, 0);
  EXPECT_NEAR(m2.ball_radius(b1), kSqrt2 * 1.4, 1e-14);
  EXPECT_NEAR(m2.parameters().probe, 1.4, 0);
  EXPECT_NEAR(m2.parameters().shrink, 0.5, 0);
}

TEST(SkinModelParameters, HiddenBallIsRedundant) {
  // A small ball at the centre of four big ones: its power cell is empty (W - d^2 = 8 - 2.25 >
  // w = 2 in every direction of a regular tetrahedron), so it is redundant in the regular
  // triangulation and the skin is that of the four big balls alone.
  const double d = 1.5;
  std::vector<Vec3> c = {Vec3(1, 1, 1).normalized() * d, Vec3(1, -1, -1).normalized() * d,
                         Vec3(-1, 1, -1).normalized() * d, Vec3(-1, -1, 1).normalized() * d};
  std::vector<double> r(4, 2.0);
  SkinParameters p;
  p.probe = 0.0;
  const SkinModel four(c, r, p);
  c.push_back(Vec3(0, 0, 0));
  r.push_back(1.0);
  const SkinModel m(c, r, p);
  EXPECT_EQ(m.num_balls(), 5u);
  EXPECT_EQ(m.hidden_balls(), 1u);
  EXPECT_EQ(four.hidden_balls(), 0u);
  EXPECT_EQ(m.num_cells(0), 4u);
  EXPECT_EQ(m.num_cells(), four.num_cells());
  EXPECT_GE(m.atom_to_ball()[4], 0);  // it has a ball, just a redundant one
  std::mt19937_64 rng(7);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 x = uniform(rng, 0.0, 6.0) * random_unit(rng);
    EXPECT_NEAR(m.value(x), four.value(x), 1e-12 * (1 + x.squaredNorm()));
  }
}

TEST(SkinModelParameters, DuplicateCentres) {
  // Two balls at one centre: the smaller (or an identical copy) is redundant; the skin is one sphere.
  for (double r2 : {1.0, 1.5}) {
    const std::vector<Vec3> c = {Vec3(0.5, 0.5, 0.5), Vec3(0.5, 0.5, 0.5), Vec3(3.0, 0.5, 0.5)};
    const std::vector<double> r = {1.5, r2, 1.2};
    SkinParameters p;
    p.probe = 0.0;
    const SkinModel m(c, r, p);
    const SkinModel ref(std::vector<Vec3>{c[0], c[2]}, std::vector<double>{1.5, 1.2}, p);
    EXPECT_EQ(m.num_balls(), 3u);
    EXPECT_EQ(m.hidden_balls(), 1u) << "r2 " << r2;
    EXPECT_EQ(m.num_cells(), ref.num_cells());
    std::mt19937_64 rng(8);
    for (int i = 0; i < 500; ++i) {
      const Vec3 x = Vec3(1.5, 0.5, 0.5) + uniform(rng, 0.0, 5.0) * random_unit(rng);
      EXPECT_NEAR(m.value(x), ref.value(x), 1e-12 * (1 + x.squaredNorm()));
    }
  }
}

TEST(SkinModelParameters, BoundingBoxAndBallsAndCellCounts) {
  Config c = config_gly();
  for (double probe : {0.0, 1.4}) {
    c.probe = probe;
    const SkinModel m = make_model(c, 0.5);
    ASSERT_EQ(m.num_balls(), c.atoms.centers.size());
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    ASSERT_EQ(m.atom_to_ball().size(), c.atoms.centers.size());
    EXPECT_EQ(m.dropped_atoms(), 0u);
    for (std::size_t i = 0; i < m.num_balls(); ++i) {
      const double R = m.ball_radius(i);
      lo = lo.cwiseMin(m.ball_center(i) - Vec3::Constant(R));
      hi = hi.cwiseMax(m.ball_center(i) + Vec3::Constant(R));
    }
    for (std::size_t a = 0; a < c.atoms.centers.size(); ++a) {
      const int b = m.atom_to_ball()[a];
      ASSERT_GE(b, 0);
      EXPECT_LT((m.ball_center(b) - c.atoms.centers[a]).norm(), 1e-14);
      EXPECT_NEAR(m.ball_radius(b), kSqrt2 * (c.atoms.radii[a] + probe), 1e-13);
    }
    const auto bb = m.bounding_box();
    EXPECT_LT((bb[0] - lo).norm(), 1e-12);
    EXPECT_LT((bb[1] - hi).norm(), 1e-12);
    // cells by dimension: V - E + F - T = 1 for a triangulation of the convex hull of the
    // non-hidden balls, and one vertex cell per non-hidden ball
    std::size_t sum = 0;
    for (int d = 0; d <= 3; ++d) sum += m.num_cells(d);
    EXPECT_EQ(sum, m.num_cells());
    const long euler = static_cast<long>(m.num_cells(0)) - static_cast<long>(m.num_cells(1)) +
                       static_cast<long>(m.num_cells(2)) - static_cast<long>(m.num_cells(3));
    EXPECT_EQ(euler, 1);
    EXPECT_EQ(m.num_cells(0), m.num_balls() - m.hidden_balls());
    std::cout << "gly probe " << probe << ": cells V/E/F/T = " << m.num_cells(0) << "/"
              << m.num_cells(1) << "/" << m.num_cells(2) << "/" << m.num_cells(3)
              << ", hidden " << m.hidden_balls() << "\n";
  }
}

// Focus and weight of every cell match the orthocentre of its simplex's balls.
TEST(SkinModelCells, FocusAndWeightAreOrthocentreOfSimplex) {
  std::vector<Config> cfgs = small_configs();
  cfgs.push_back(config_gly());
  for (const Config& c : cfgs) {
    const SkinModel m = make_model(c, 0.5);
    std::array<std::size_t, 4> count{};
    for (CellId id = 0; id < static_cast<CellId>(m.num_cells()); ++id) {
      const int dim = m.cell_dimension(id);
      ASSERT_GE(dim, 0);
      ASSERT_LE(dim, 3);
      ++count[dim];
      const auto v = m.cell_vertices(id);
      std::vector<Vec3> p;
      std::vector<double> w;
      std::set<int> distinct;
      for (int k = 0; k < 4; ++k) {
        if (k <= dim) {
          ASSERT_GE(v[k], 0);
          ASSERT_LT(v[k], static_cast<int>(m.num_balls()));
          p.push_back(m.ball_center(v[k]));
          w.push_back(m.ball_radius(v[k]) * m.ball_radius(v[k]));
          distinct.insert(v[k]);
        } else {
          EXPECT_EQ(v[k], -1);
        }
      }
      EXPECT_EQ(distinct.size(), static_cast<std::size_t>(dim + 1));
      Vec3 z;
      double wz;
      orthocentre(p, w, z, wz);
      const double scale = 1.0 + w[0];
      EXPECT_LT((m.cell_focus(id) - z).norm(), 1e-9 * std::sqrt(scale)) << c.name << " cell " << id;
      EXPECT_NEAR(m.cell_weight(id), wz, 1e-9 * scale) << c.name << " cell " << id;
    }
    for (int d = 0; d <= 3; ++d) EXPECT_EQ(count[d], m.num_cells(d)) << c.name;
  }
}

// value(x, c) and gradient(x, c) evaluate the quadric of cell c itself (also for x outside c):
// |u_perp|^2 - s/(1-s)|u_par|^2 - s w_X, gradient 2 u_perp - 2 s/(1-s) u_par.
TEST(SkinModelCells, ExplicitCellEvaluatesThatCellsQuadric) {
  std::mt19937_64 rng(21);
  std::vector<Config> cfgs = small_configs();
  cfgs.push_back(config_gly());
  for (const Config& c : cfgs) {
    for (double s : kShrinks) {
      const SkinModel m = make_model(c, s);
      const auto bb = m.bounding_box();
      const int ncells = static_cast<int>(m.num_cells());
      for (int i = 0; i < 500; ++i) {
        const Vec3 x = random_in_box(rng, bb[0], bb[1]);
        const CellId cell = std::uniform_int_distribution<int>(0, ncells - 1)(rng);
        const int dim = m.cell_dimension(cell);
        const auto v = m.cell_vertices(cell);
        const Vec3 u = x - m.cell_focus(cell);
        Vec3 upar = Vec3::Zero();
        if (dim == 3) {
          upar = u;
        } else if (dim == 1) {
          const Vec3 e = (m.ball_center(v[1]) - m.ball_center(v[0])).normalized();
          upar = u.dot(e) * e;
        } else if (dim == 2) {
          const Vec3 n = (m.ball_center(v[1]) - m.ball_center(v[0]))
                             .cross(m.ball_center(v[2]) - m.ball_center(v[0]))
                             .normalized();
          upar = u - u.dot(n) * n;
        }
        const Vec3 uperp = u - upar;
        const double f = uperp.squaredNorm() - s / (1 - s) * upar.squaredNorm() - s * m.cell_weight(cell);
        const Vec3 g = 2.0 * uperp - 2.0 * s / (1 - s) * upar;
        const double scale = 1.0 + u.squaredNorm() / (1 - s) + std::abs(m.cell_weight(cell));
        EXPECT_NEAR(m.value(x, cell), f, 1e-12 * scale) << c.name << " s " << s << " cell dim " << dim;
        EXPECT_LT((m.gradient(x, cell) - g).norm(), 1e-12 * std::sqrt(scale) / (1 - s)) << c.name;
      }
    }
  }
}

// =============================================================================================
// One ball: the skin is the sphere of radius sqrt(s) R.
// =============================================================================================

TEST(SkinModelOneBall, SphereOfRadiusSqrtSR) {
  std::mt19937_64 rng(1);
  for (double probe : {0.0, 1.4}) {
    for (double s : kShrinks) {
      const Vec3 ctr(0.3, -1.2, 2.5);
      const double r = 1.7;
      SkinParameters prm;
      prm.probe = probe;
      prm.shrink = s;
      const SkinModel m({ctr}, {r}, prm);
      const double R = kSqrt2 * (r + probe);
      const double rs = std::sqrt(s) * R;
      ASSERT_EQ(m.num_balls(), 1u);
      EXPECT_NEAR(m.ball_radius(0), R, 1e-14 * R);
      EXPECT_EQ(m.num_cells(), 1u);
      EXPECT_EQ(m.num_cells(0), 1u);
      EXPECT_EQ(m.cell_dimension(0), 0);
      EXPECT_LT((m.cell_focus(0) - ctr).norm(), 1e-14);
      EXPECT_NEAR(m.cell_weight(0), R * R, 1e-13 * R * R);
      const auto bb = m.bounding_box();
      EXPECT_LT((bb[0] - (ctr - Vec3::Constant(R))).norm(), 1e-13);
      EXPECT_LT((bb[1] - (ctr + Vec3::Constant(R))).norm(), 1e-13);
      for (int i = 0; i < 300; ++i) {
        const Vec3 u = random_unit(rng);
        const Vec3 x = ctr + rs * u;
        EXPECT_NEAR(m.value(x), 0.0, 1e-12 * R * R) << "s " << s << " probe " << probe;
        EXPECT_TRUE(m.inside(ctr + 0.999 * rs * u));
        EXPECT_FALSE(m.inside(ctr + 1.001 * rs * u));
        EXPECT_TRUE(m.inside(ctr + 0.01 * rs * u));
        EXPECT_FALSE(m.inside(ctr + 5.0 * rs * u));
        // value anywhere is |x - c|^2 - s R^2
        const Vec3 y = ctr + uniform(rng, 0.0, 3.0) * R * u;
        EXPECT_NEAR(m.value(y), (y - ctr).squaredNorm() - s * R * R, 1e-12 * (1 + (y - ctr).squaredNorm()));
        EXPECT_LT((m.gradient(y) - 2.0 * (y - ctr)).norm(), 1e-12 * (1 + R));
        EXPECT_LT((m.normal(x) - u).norm(), 1e-12);
        EXPECT_NEAR(m.local_length_scale(x), rs, 1e-12 * rs);
        const auto k = m.principal_curvatures(x);
        EXPECT_NEAR(k[0], 1.0 / rs, 1e-12 / rs);
        EXPECT_NEAR(k[1], 1.0 / rs, 1e-12 / rs);
        // projection lands on the sphere along the radius
        const Vec3 q = ctr + uniform(rng, 0.3, 1.8) * rs * u;
        CellId pc = -2;
        const auto p = m.project(q, 2.0 * rs, &pc);
        ASSERT_TRUE(p.has_value());
        EXPECT_LT((*p - x).norm(), 1e-12 * R);
        EXPECT_EQ(pc, 0);
        // a segment through the centre crosses twice, at the right places
        const Vec3 a = ctr - 2.0 * rs * u, b = ctr + 2.0 * rs * u;
        const auto t = m.segment_intersections(a, b);
        ASSERT_EQ(t.size(), 2u);
        EXPECT_NEAR(t[0], 0.25, 1e-12);
        EXPECT_NEAR(t[1], 0.75, 1e-12);
        const auto tr = m.ray_intersection(ctr, u, 10.0 * R);
        ASSERT_TRUE(tr.has_value());
        EXPECT_NEAR(*tr, rs, 1e-12 * rs);
        EXPECT_FALSE(m.ray_intersection(ctr + 2.0 * rs * u, u, 10.0 * R).has_value());
        EXPECT_FALSE(m.ray_intersection(ctr, u, 0.9 * rs).has_value());
      }
    }
  }
}

// =============================================================================================
// The value and gradient agree with the independent definition min_{b in conv B} |x-z_b|^2 - s w_b.
// =============================================================================================

TEST(SkinModelReference, ValueAndGradientMatchConvexCombinationDefinition) {
  std::mt19937_64 rng(2);
  std::vector<Config> cfgs = small_configs();
  // the hidden-ball configuration too
  Config hidden;
  hidden.name = "hidden";
  hidden.atoms.centers = {Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(3.5, 0.4, 0)};
  hidden.atoms.radii = {2.0, 0.4, 1.3};
  cfgs.push_back(hidden);
  for (const Config& c : cfgs) {
    const auto balls = ref_balls(c.atoms, c.probe);
    for (double s : kShrinks) {
      const SkinModel m = make_model(c, s);
      const auto bb = m.bounding_box();
      const Vec3 lo = bb[0] - Vec3::Constant(1.0), hi = bb[1] + Vec3::Constant(1.0);
      int checked = 0;
      double max_err = 0, max_gerr = 0;
      for (int i = 0; i < 800; ++i) {
        const Vec3 x = random_in_box(rng, lo, hi);
        const RefResult ref = ref_value(balls, s, x);
        const double f = m.value(x);
        const Vec3 g = m.gradient(x);
        const double scale = 1.0 + (x - ref.zb).squaredNorm();
        const double err = std::abs(f - ref.value) / scale;
        const double gerr = (g - 2.0 * (x - ref.zb)).norm() / std::sqrt(scale);
        max_err = std::max(max_err, err);
        max_gerr = std::max(max_gerr, gerr);
        EXPECT_LT(err, 1e-10) << c.name << " s " << s << " x " << x.transpose() << " f " << f
                              << " ref " << ref.value;
        EXPECT_LT(gerr, 1e-8) << c.name << " s " << s << " x " << x.transpose();
        EXPECT_EQ(m.inside(x), ref.value < 0) << c.name << " s " << s;
        ++checked;
      }
      std::cout << c.name << " s " << s << ": " << checked << " points, max rel value err " << max_err
                << ", max rel gradient err " << max_gerr << "\n";
    }
  }
}

// =============================================================================================
// Each patch type carries skin in the designed configurations, and rho agrees with the curvature
// of the level set computed by finite differences (and with the closed forms of the doc).
// =============================================================================================

namespace {

struct CurvatureStats {
  std::array<int, 4> points_by_dim{};
  int fd_from_reference = 0;
  int other_range_meridian_dominates = 0;
  int other_range_parallel_dominates = 0;
  double max_rho_err = 0;
};

void check_curvatures(const SkinModel& m, const Config& c, double s, CurvatureStats& st,
                      const std::vector<SkinPoint>& pts, bool have_reference) {
  const auto balls = ref_balls(c.atoms, c.probe);
  const double h = 1e-3;  // f is a quadric in a cell: central differences are exact but for rounding
  for (const SkinPoint& sp : pts) {
    const Vec3& x = sp.x;
    const CellId cell = sp.cell;
    ASSERT_TRUE(m.cell_contains(cell, x, 1e-9));
    ++st.points_by_dim[sp.dim];
    Derivs d;
    if (have_reference && stencil_inside(m, cell, x, h)) {
      d = fd_derivs([&](const Vec3& y) { return ref_value(balls, s, y).value; }, x, h);
      ++st.fd_from_reference;
    } else {
      d = fd_derivs([&](const Vec3& y) { return m.value(y, cell); }, x, h);
    }
    const auto kfd = curvatures_from(d);
    const double kmax = std::max(std::abs(kfd[0]), std::abs(kfd[1]));
    const double rho_fd = 1.0 / kmax;
    const double rho = m.local_length_scale(x, cell);
    const double rel = std::abs(rho - rho_fd) / rho_fd;
    st.max_rho_err = std::max(st.max_rho_err, rel);
    EXPECT_LT(rel, 1e-6) << c.name << " s " << s << " dim " << sp.dim << " x " << x.transpose()
                         << " rho " << rho << " fd " << rho_fd;
    const auto k = m.principal_curvatures(x, cell);
    EXPECT_NEAR(k[0], kfd[0], 1e-6 * kmax) << c.name << " s " << s << " dim " << sp.dim;
    EXPECT_NEAR(k[1], kfd[1], 1e-6 * kmax) << c.name << " s " << s << " dim " << sp.dim;
    // normal: the unit gradient, pointing out of the body
    EXPECT_LT((m.normal(x, cell) - d.g.normalized()).norm(), 1e-7) << c.name << " dim " << sp.dim;
    EXPECT_LT((m.gradient(x, cell) - d.g).norm(), 1e-7 * (1 + d.g.norm()));
    // rho is the same without the explicit cell
    EXPECT_NEAR(m.local_length_scale(x), rho, 1e-9 * rho);

    // closed forms of ../shared/docs/skin-surface.md
    const Vec3 z = m.cell_focus(cell);
    const double wX = m.cell_weight(cell);
    const Vec3 v = x - z;
    const auto vert = m.cell_vertices(cell);
    if (s == 0.5) {
      EXPECT_NEAR(rho, v.norm(), 1e-9 * rho) << c.name << " dim " << sp.dim << ": rho = |x - z_X| at s = 1/2";
    }
    if (sp.dim == 0) {
      EXPECT_NEAR(rho_fd, std::sqrt(s * wX), 1e-6 * rho_fd) << c.name;
    } else if (sp.dim == 3) {
      ASSERT_LT(wX, 0.0);
      EXPECT_NEAR(rho_fd, std::sqrt(-(1 - s) * wX), 1e-6 * rho_fd) << c.name;
    } else {
      Vec3 axis;
      if (sp.dim == 1) {
        axis = (m.ball_center(vert[1]) - m.ball_center(vert[0])).normalized();
      } else {
        axis = (m.ball_center(vert[1]) - m.ball_center(vert[0]))
                   .cross(m.ball_center(vert[2]) - m.ball_center(vert[0]))
                   .normalized();
      }
      const double y = v.dot(axis);
      // The doc's closed form, valid for edges with s <= 1/2 and triangles with s >= 1/2 (the
      // parallel curvature 1/N, N = |grad f| / 2).
      const double coeff = sp.dim == 1 ? (1 - 2 * s) / ((1 - s) * (1 - s)) : (2 * s - 1) / (s * s);
      const double rho_parallel = std::sqrt(v.squaredNorm() - coeff * y * y);
      // meridian curvature of the surface of revolution: a |c| / N^3 (edge a = s/(1-s),
      // c = s w_X; triangle a = (1-s)/s, c = -(1-s) w_X)
      const double a = sp.dim == 1 ? s / (1 - s) : (1 - s) / s;
      const double cc = sp.dim == 1 ? s * wX : -(1 - s) * wX;
      const double rho_meridian = std::pow(rho_parallel, 3) / (a * std::abs(cc));
      const bool doc_range = (sp.dim == 1 && s <= 0.5) || (sp.dim == 2 && s >= 0.5);
      if (doc_range) {
        EXPECT_NEAR(rho_fd, rho_parallel, 1e-6 * rho_fd)
            << c.name << " dim " << sp.dim << " s " << s << ": doc closed form";
      } else {
        // the two candidates: the finite-difference truth must be one of them (the smaller)
        EXPECT_NEAR(rho_fd, std::min(rho_parallel, rho_meridian), 1e-6 * rho_fd) << c.name;
        if (std::abs(rho_fd - rho_meridian) <= 1e-6 * rho_fd) ++st.other_range_meridian_dominates;
        else ++st.other_range_parallel_dominates;
      }
    }
  }
}

}  // namespace

TEST(SkinModelCurvature, EveryPatchTypeAgreesWithFiniteDifferences) {
  std::vector<Config> cfgs = small_configs();
  // which configurations must show which patch types (for every s)
  const std::map<std::string, std::array<bool, 4>> must = {
      {"one_ball", {true, false, false, false}},
      {"two_balls", {true, true, false, false}},
      {"three_filled", {true, true, true, false}},
      {"three_ring", {true, true, true, false}},
      {"tetra_hole", {true, true, true, true}},
      {"cluster7", {true, true, false, false}},
      {"collinear3", {true, true, false, false}},
      {"hexagon", {true, true, false, false}},
  };
  std::array<int, 4> total{};
  for (const Config& c : cfgs) {
    for (double s : kShrinks) {
      const SkinModel m = make_model(c, s);
      const auto pts = sample_skin(m, c, 80, 77);
      CurvatureStats st;
      check_curvatures(m, c, s, st, pts, true);
      for (int d = 0; d < 4; ++d) {
        total[d] += st.points_by_dim[d];
        if (must.at(c.name)[d]) {
          EXPECT_GT(st.points_by_dim[d], 0) << c.name << " s " << s << ": no skin point in a cell of dim " << d;
        }
      }
      std::cout << c.name << " s " << s << ": skin points by cell dim " << st.points_by_dim[0] << "/"
                << st.points_by_dim[1] << "/" << st.points_by_dim[2] << "/" << st.points_by_dim[3]
                << ", FD of reference " << st.fd_from_reference << ", max rel rho err "
                << st.max_rho_err << ", outside doc range: meridian " << st.other_range_meridian_dominates
                << " parallel " << st.other_range_parallel_dominates << "\n";
    }
  }
  for (int d = 0; d < 4; ++d) EXPECT_GT(total[d], 50) << "dim " << d;
}

TEST(SkinModelCurvature, MoleculeAgreesWithFiniteDifferences) {
  Config c = config_gly();
  for (double probe : {0.0, 1.4}) {
    c.probe = probe;
    for (double s : kShrinks) {
      const SkinModel m = make_model(c, s);
      const auto pts = sample_skin(m, c, 50, 78);
      CurvatureStats st;
      check_curvatures(m, c, s, st, pts, false);
      std::cout << "gly probe " << probe << " s " << s << ": skin points by cell dim "
                << st.points_by_dim[0] << "/" << st.points_by_dim[1] << "/" << st.points_by_dim[2]
                << "/" << st.points_by_dim[3] << ", max rel rho err " << st.max_rho_err
                << ", outside doc range: meridian " << st.other_range_meridian_dominates << " parallel "
                << st.other_range_parallel_dominates << "\n";
      EXPECT_GT(st.points_by_dim[0], 0);
      EXPECT_GT(st.points_by_dim[1], 0);
    }
  }
}

// =============================================================================================
// C^1 continuity across mixed-cell boundaries; continuity of rho on the skin.
// =============================================================================================

TEST(SkinModelContinuity, ValueAndGradientAgreeAcrossCellBoundaries) {
  std::vector<Config> cfgs = small_configs();
  cfgs.push_back(config_gly());
  std::mt19937_64 rng(3);
  for (const Config& c : cfgs) {
    if (c.name == "one_ball") continue;
    for (double s : kShrinks) {
      const SkinModel m = make_model(c, s);
      const auto bb = m.bounding_box();
      const Vec3 lo = bb[0] - Vec3::Constant(0.5), hi = bb[1] + Vec3::Constant(0.5);
      int boundaries = 0;
      std::set<std::pair<int, int>> dim_pairs;
      double max_ferr = 0, max_gerr = 0;
      for (int i = 0; i < 1500; ++i) {
        const Vec3 x = random_in_box(rng, lo, hi);
        const Vec3 y = x + uniform(rng, 0.05, 2.0) * random_unit(rng);
        const CellId A = m.locate(x);
        if (m.locate(y, A) == A) continue;
        Vec3 in = x, out = y;  // in: inside A; out: not in A (cells are convex)
        for (int it = 0; it < 200 && (out - in).norm() > 1e-13; ++it) {
          const Vec3 mid = 0.5 * (in + out);
          if (m.locate(mid, A) == A) in = mid; else out = mid;
        }
        const CellId B = m.locate(out, A);
        ASSERT_NE(A, B);
        const Vec3 p = out;
        EXPECT_TRUE(m.cell_contains(A, p, 1e-9)) << c.name;
        EXPECT_TRUE(m.cell_contains(B, p, 1e-9)) << c.name;
        const double fa = m.value(p, A), fb = m.value(p, B);
        const Vec3 ga = m.gradient(p, A), gb = m.gradient(p, B);
        const double scale = 1.0 + ga.squaredNorm() / 4 + std::abs(fa);
        const double ferr = std::abs(fa - fb) / scale;
        const double gerr = (ga - gb).norm() / (1.0 + ga.norm());
        max_ferr = std::max(max_ferr, ferr);
        max_gerr = std::max(max_gerr, gerr);
        EXPECT_LT(ferr, 1e-9) << c.name << " s " << s << " cells " << A << "(" << m.cell_dimension(A) << ") "
                              << B << "(" << m.cell_dimension(B) << ") at " << p.transpose();
        EXPECT_LT(gerr, 1e-9) << c.name << " s " << s << " cells " << A << "(" << m.cell_dimension(A) << ") "
                              << B << "(" << m.cell_dimension(B) << ")";
        dim_pairs.insert({std::min(m.cell_dimension(A), m.cell_dimension(B)),
                          std::max(m.cell_dimension(A), m.cell_dimension(B))});
        ++boundaries;
      }
      std::cout << c.name << " s " << s << ": " << boundaries << " boundary points, dim pairs " << dim_pairs.size()
                << ", max rel value jump " << max_ferr << ", max rel gradient jump " << max_gerr << "\n";
      EXPECT_GT(boundaries, 100) << c.name;
    }
  }
}

namespace {

// Nearest crossing of the line q + t n(q), |t| <= reach, found by sampling and bisection.
std::optional<Vec3> my_project(const SkinModel& m, const Vec3& q, double reach, int nsamples = 100) {
  const Vec3 n = m.gradient(q).normalized();
  const auto up = my_crossings(m, q, q + reach * n, nsamples);
  const auto dn = my_crossings(m, q, q - reach * n, nsamples);
  std::optional<Vec3> best;
  for (const auto* v : {&up, &dn})
    if (!v->empty() && (!best || ((*v)[0] - q).norm() < (*best - q).norm())) best = (*v)[0];
  return best;
}

}  // namespace

TEST(SkinModelContinuity, LocalLengthScaleIsContinuousOnTheSkin) {
  std::vector<Config> cfgs = small_configs();
  cfgs.push_back(config_gly());
  std::mt19937_64 rng(4);
  for (const Config& c : cfgs) {
    for (double s : kShrinks) {
      const SkinModel m = make_model(c, s);
      auto pts = sample_skin(m, c, 25, 79);
      if (pts.size() > 80) pts.resize(80);
      int found = 0;
      double max_err = 0;
      for (const SkinPoint& sp : pts) {
        // walk along the skin in a random tangent direction until the cell changes
        const Vec3 n = m.normal(sp.x, sp.cell);
        Vec3 t = random_unit(rng);
        t = (t - t.dot(n) * n).normalized();
        std::optional<Vec3> other;
        for (double step = 0.05; step <= 1.0; step += 0.05) {
          auto y = my_project(m, sp.x + step * t, 0.5, 50);
          if (!y) break;
          if (m.locate(*y) != sp.cell) { other = y; break; }
        }
        if (!other) continue;
        Vec3 a = sp.x, b = *other;
        bool ok = true;
        for (int it = 0; it < 60 && (a - b).norm() > 1e-11; ++it) {
          auto mid = my_project(m, 0.5 * (a + b), std::max(1e-4, (a - b).norm()), 20);
          if (!mid) { ok = false; break; }
          if (m.locate(*mid) == sp.cell) a = *mid; else b = *mid;
        }
        if (!ok || (a - b).norm() > 1e-10) continue;
        const CellId A = sp.cell, B = m.locate(b);
        const double ra = m.local_length_scale(b, A), rb = m.local_length_scale(b, B);
        const double err = std::abs(ra - rb) / std::min(ra, rb);
        max_err = std::max(max_err, err);
        // Only for s = 1/2 is the maximum curvature continuous: for other s the maximum of the
        // two principal curvatures of neighbouring quadrics differs on their common boundary
        // (e.g. vertex/edge for s > 1/2: the edge's meridian curvature s^2 w_X / ((1-s)(s w_i)^1.5)
        // exceeds the sphere's 1/sqrt(s w_i) when s w_X > (1-s) w_i). Reported, not asserted.
        if (s == 0.5) {
          EXPECT_LT(err, 1e-7) << c.name << " s " << s << " cells dim " << m.cell_dimension(A) << "/"
                             << m.cell_dimension(B) << " at " << b.transpose() << " rho " << ra << " vs " << rb;
        }
        ++found;
      }
      std::cout << c.name << " s " << s << ": " << found << " skin points on cell boundaries, max rel rho jump "
                << max_err << (s == 0.5 ? "" : "  (s != 1/2: not asserted)") << "\n";
      if (c.name != "one_ball") {
        EXPECT_GT(found, 2) << c.name;
      }
    }
  }
}

// =============================================================================================
// Lipschitz: |rho(x) - rho(y)| <= |x - y| on the skin.
// =============================================================================================

TEST(SkinModelLipschitz, LocalLengthScaleIsOneLipschitz) {
  std::vector<Config> cfgs = small_configs();
  cfgs.push_back(config_gly());
  std::mt19937_64 rng(5);
  for (const Config& c : cfgs) {
    for (double s : kShrinks) {
      const SkinModel m = make_model(c, s);
      const auto pts = sample_skin(m, c, 40, 80);
      int pairs = 0;
      double worst = -1e300;
      for (const SkinPoint& sp : pts) {
        for (int k = 0; k < 4; ++k) {
          const double delta = uniform(rng, 0.01, 0.6);
          const auto y = my_project(m, sp.x + delta * random_unit(rng), 0.6);
          if (!y) continue;
          const double rx = m.local_length_scale(sp.x), ry = m.local_length_scale(*y);
          const double d = (sp.x - *y).norm();
          worst = std::max(worst, std::abs(rx - ry) - d);
          // 1-Lipschitz holds for s = 1/2 (rho = |x - z_X|); for other s rho jumps across cell
          // boundaries (see LocalLengthScaleIsContinuousOnTheSkin), reported only
          if (s == 0.5) {
          EXPECT_LE(std::abs(rx - ry), d + 1e-9) << c.name << " s " << s << " x " << sp.x.transpose() << " y "
                                                 << y->transpose() << " rho " << rx << " " << ry;
        }
          ++pairs;
        }
      }
      std::cout << c.name << " s " << s << ": " << pairs << " pairs, max |drho| - |dx| = " << worst
                << (s == 0.5 ? "" : "  (s != 1/2: not asserted)") << "\n";
      EXPECT_GT(pairs, 50);
    }
  }
}

// =============================================================================================
// locate / cell_contains
// =============================================================================================

TEST(SkinModelLocate, ReturnedCellContainsPointWithAndWithoutHint) {
  std::mt19937_64 rng(6);
  std::vector<Config> cfgs = small_configs();
  cfgs.push_back(config_gly());
  Config helix;
  helix.name = "membrane-helix";
  helix.atoms = read_pqr(kMoleculeDir + "membrane-helix.pqr");
  helix.probe = 1.4;
  cfgs.push_back(helix);
  for (const Config& c : cfgs) {
    const SkinModel m = make_model(c, 0.5);
    const auto bb = m.bounding_box();
    const Vec3 lo = bb[0] - Vec3::Constant(2.0), hi = bb[1] + Vec3::Constant(2.0);
    const int ncells = static_cast<int>(m.num_cells());
    for (int i = 0; i < 3000; ++i) {
      const Vec3 x = random_in_box(rng, lo, hi);
      const CellId a = m.locate(x);
      ASSERT_GE(a, 0);
      ASSERT_LT(a, ncells);
      EXPECT_TRUE(m.cell_contains(a, x, 1e-9)) << c.name << " x " << x.transpose();
      const CellId hint = std::uniform_int_distribution<int>(0, ncells - 1)(rng);
      const CellId b = m.locate(x, hint);
      ASSERT_GE(b, 0);
      ASSERT_LT(b, ncells);
      EXPECT_TRUE(m.cell_contains(b, x, 1e-9)) << c.name << " hint " << hint;
      const double fa = m.value(x, a), fb = m.value(x, b), f = m.value(x);
      EXPECT_NEAR(fa, fb, 1e-9 * (1 + std::abs(fa))) << c.name;
      EXPECT_NEAR(f, fa, 1e-9 * (1 + std::abs(fa))) << c.name;
      EXPECT_EQ(m.locate(x, -1), a);
    }
    // far away points are located too (the mixed cells tile space)
    for (int i = 0; i < 200; ++i) {
      const Vec3 x = 0.5 * (bb[0] + bb[1]) + uniform(rng, 50.0, 1000.0) * random_unit(rng);
      const CellId a = m.locate(x);
      ASSERT_GE(a, 0);
      EXPECT_TRUE(m.cell_contains(a, x, 1e-9 * (1 + x.norm()))) << c.name;
      EXPECT_GT(m.value(x), 0.0);
    }
  }
}

TEST(SkinModelLocate, MixedCellsTileSpace) {
  // Brute force over all cells: a random point lies in exactly one mixed cell.
  std::mt19937_64 rng(7);
  std::vector<Config> cfgs = small_configs();
  cfgs.push_back(config_gly());
  for (const Config& c : cfgs) {
    for (double s : {0.3, 0.5}) {
      const SkinModel m = make_model(c, s);
      const auto bb = m.bounding_box();
      const Vec3 lo = bb[0] - Vec3::Constant(3.0), hi = bb[1] + Vec3::Constant(3.0);
      std::map<int, int> histogram;
      for (int i = 0; i < 1000; ++i) {
        const Vec3 x = random_in_box(rng, lo, hi);
        int count = 0;
        CellId which = -1;
        for (CellId id = 0; id < static_cast<CellId>(m.num_cells()); ++id)
          if (m.cell_contains(id, x, 0.0)) { ++count; which = id; }
        ++histogram[count];
        EXPECT_EQ(count, 1) << c.name << " s " << s << " x " << x.transpose();
        if (count == 1) {
          EXPECT_EQ(m.locate(x), which) << c.name;
        }
      }
      if (histogram.size() > 1 || histogram.count(1) == 0) {
        for (auto [k, v] : histogram) std::cout << c.name << " s " << s << ": " << v << " points in " << k << " cells\n";
      }
    }
  }
}

// =============================================================================================
// Projection
// =============================================================================================

TEST(SkinModelProjection, ProjectLandsOnTheSkinAtTheNearestCrossing) {
  std::mt19937_64 rng(8);
  std::vector<Config> cfgs = small_configs();
  cfgs.push_back(config_gly());
  for (const Config& c : cfgs) {
    for (double s : kShrinks) {
      const SkinModel m = make_model(c, s);
      auto pts = sample_skin(m, c, 15, 81);
      if (pts.size() > 60) pts.resize(60);
      int ok = 0, none = 0;
      for (const SkinPoint& sp : pts) {
        for (int k = 0; k < 2; ++k) {
          const Vec3 q = sp.x + uniform(rng, 0.0, 1.0) * random_unit(rng);
          const double maxd = 1.5;
          CellId pc = -2;
          const auto p = m.project(q, maxd, &pc);
          // independent: the crossings of the line q + t n(q), |t| <= maxd
          const Vec3 n = m.normal(q);
          const auto up = my_crossings(m, q, q + maxd * n, 600);
          const auto dn = my_crossings(m, q, q - maxd * n, 600);
          double nearest = 1e300;
          for (const auto* v : {&up, &dn})
            if (!v->empty()) nearest = std::min(nearest, ((*v)[0] - q).norm());
          if (!p) {
            ++none;
            EXPECT_GT(nearest, maxd - 1e-3) << c.name << " project returned nullopt but a crossing is at "
                                            << nearest << " from " << q.transpose();
            continue;
          }
          ++ok;
          EXPECT_LT(distance_estimate(m, *p), 1e-10) << c.name << " s " << s;
          EXPECT_LT(((*p - q).cross(n)).norm(), 1e-9) << c.name << ": not on the normal line";
          EXPECT_LE((*p - q).norm(), maxd + 1e-9);
          EXPECT_NEAR((*p - q).norm(), nearest, 1e-6) << c.name << " s " << s << ": not the nearest crossing";
          ASSERT_GE(pc, 0);
          EXPECT_TRUE(m.cell_contains(pc, *p, 1e-9)) << c.name;
          // project_along a random direction (unit and scaled)
          const Vec3 d = random_unit(rng);
          CellId pc2 = -2;
          const auto p2 = m.project_along(q, d, maxd, &pc2);
          const auto up2 = my_crossings(m, q, q + maxd * d, 600);
          const auto dn2 = my_crossings(m, q, q - maxd * d, 600);
          double nearest2 = 1e300;
          for (const auto* v : {&up2, &dn2})
            if (!v->empty()) nearest2 = std::min(nearest2, ((*v)[0] - q).norm());
          if (!p2) {
            EXPECT_GT(nearest2, maxd - 1e-3) << c.name << ": project_along missed a crossing";
            continue;
          }
          EXPECT_LT(distance_estimate(m, *p2), 1e-10) << c.name;
          EXPECT_LT(((*p2 - q).cross(d)).norm(), 1e-9) << c.name << ": not on the line";
          EXPECT_NEAR((*p2 - q).norm(), nearest2, 1e-6) << c.name << ": project_along not the nearest crossing";
          ASSERT_GE(pc2, 0);
          EXPECT_TRUE(m.cell_contains(pc2, *p2, 1e-9));
          if (nearest2 < maxd / 3.0) {
            const auto p3 = m.project_along(q, 3.0 * d, maxd);
            ASSERT_TRUE(p3.has_value());
            EXPECT_LT((*p3 - *p2).norm(), 1e-9) << c.name << ": direction scale changes the result";
          }
        }
      }
      EXPECT_GT(ok, 2 * none) << c.name;
    }
  }
  // nothing within reach
  const SkinModel m = make_model(config_two_balls(), 0.5);
  EXPECT_FALSE(m.project(Vec3(100, 0, 0), 1.0).has_value());
  EXPECT_FALSE(m.project_along(Vec3(100, 0, 0), Vec3(0, 1, 0), 50.0).has_value());
  EXPECT_TRUE(m.project(Vec3(100, 0, 0), 200.0).has_value());
}

// =============================================================================================
// Segment and ray intersections
// =============================================================================================

TEST(SkinModelIntersection, SegmentIntersectionsMatchDenseSampling) {
  std::mt19937_64 rng(9);
  std::vector<Config> cfgs = small_configs();
  cfgs.push_back(config_gly());
  const int N = 20000;
  int total_crossings = 0, total_segments = 0, tangential_pairs = 0;
  for (const Config& c : cfgs) {
    for (double s : kShrinks) {
      const SkinModel m = make_model(c, s);
      const auto bb = m.bounding_box();
      const double ext = (bb[1] - bb[0]).norm();
      const int nseg = c.name == "gly" ? 24 : 12;
      for (int i = 0; i < nseg; ++i) {
        Vec3 a, b;
        // through a random ball (so that it crosses the skin), long or short
        const std::size_t ball = std::uniform_int_distribution<std::size_t>(0, m.num_balls() - 1)(rng);
        const Vec3 p = m.ball_center(ball) + uniform(rng, 0.0, 1.0) * m.ball_radius(ball) * random_unit(rng);
        const Vec3 d = random_unit(rng);
        if (i % 3 == 2) {
          a = p;
          b = p + uniform(rng, 0.5, 3.0) * d;
        } else {
          a = p - 0.7 * ext * d;
          b = p + 0.7 * ext * d;
        }
        const auto t = m.segment_intersections(a, b);
        for (std::size_t k = 0; k < t.size(); ++k) {
          EXPECT_GE(t[k], 0.0);
          EXPECT_LE(t[k], 1.0);
          if (k > 0) {
            EXPECT_LT(t[k - 1], t[k]) << "not ascending";
          }
          EXPECT_LT(distance_estimate(m, a + t[k] * (b - a)), 1e-9) << c.name << " s " << s << " t " << t[k];
        }
        // dense sampling of the sign
        CellId hint = m.locate(a);
        bool prev = m.value(a, hint) < 0;
        std::vector<int> change_intervals;  // k: sign differs between samples k-1 and k
        for (int k = 1; k <= N; ++k) {
          const Vec3 x = a + (static_cast<double>(k) / N) * (b - a);
          hint = m.locate(x, hint);
          const bool cur = m.value(x, hint) < 0;
          if (cur != prev) change_intervals.push_back(k);
          prev = cur;
        }
        const double eps = 1e-9;
        // every sign change has a reported crossing in its interval
        for (int k : change_intervals) {
          const double t0 = (k - 1.0) / N - eps, t1 = static_cast<double>(k) / N + eps;
          const bool hit = std::any_of(t.begin(), t.end(), [&](double tk) { return tk >= t0 && tk <= t1; });
          EXPECT_TRUE(hit) << c.name << " s " << s << ": sign change in [" << t0 << ", " << t1
                           << "] without a reported crossing";
        }
        // every reported crossing is at a sign change, or one of a tangential pair closer than the
        // sample spacing (which the sampling cannot see)
        int tangential = 0;
        for (std::size_t j = 0; j < t.size(); ++j) {
          const bool at_change = std::any_of(change_intervals.begin(), change_intervals.end(), [&](int k) {
            return t[j] >= (k - 1.0) / N - eps && t[j] <= static_cast<double>(k) / N + eps;
          });
          if (at_change) continue;
          const bool paired = (j > 0 && t[j] - t[j - 1] < 1.0 / N) || (j + 1 < t.size() && t[j + 1] - t[j] < 1.0 / N);
          EXPECT_TRUE(paired) << c.name << " s " << s << ": crossing at t = " << t[j] << " without a sign change";
          ++tangential;
        }
        tangential_pairs += tangential / 2;
        EXPECT_EQ(static_cast<int>(t.size()) - tangential, static_cast<int>(change_intervals.size()))
            << c.name << " s " << s << ": " << t.size() << " crossings reported, " << change_intervals.size()
            << " sign changes";
        total_crossings += static_cast<int>(t.size());
        ++total_segments;

        // ray: first crossing, with a non-unit direction
        const Vec3 dr = 2.5 * (b - a);
        const auto tr = m.ray_intersection(a, dr, 1.0 / 2.5);
        if (t.empty()) {
          EXPECT_FALSE(tr.has_value()) << c.name;
        } else {
          ASSERT_TRUE(tr.has_value()) << c.name;
          // the ray parameter is along a + t d, d = 2.5 (b - a): t_ray = t_seg / 2.5
          EXPECT_NEAR(*tr * 2.5, t[0], 1e-9) << c.name;
        }
        if (!t.empty()) {
          const auto tr2 = m.ray_intersection(a, b - a, 0.999 * t[0]);
          EXPECT_FALSE(tr2.has_value());
        }
      }
    }
  }
  std::cout << total_segments << " segments, " << total_crossings << " crossings, " << tangential_pairs
            << " tangential pairs\n";
  EXPECT_GT(total_crossings, 100);
}

TEST(SkinModelIntersection, SegmentInsideOneCellAndHints) {
  // crossings do not depend on the hint
  std::mt19937_64 rng(10);
  Config c = config_tetra_hole();
  set_tetra_origin(c);
  for (double s : kShrinks) {
    const SkinModel m = make_model(c, s);
    for (int i = 0; i < 100; ++i) {
      const Vec3 a = c.interior_origins[0] + 0.1 * random_unit(rng);
      const Vec3 b = a + 4.0 * random_unit(rng);
      const auto t0 = m.segment_intersections(a, b);
      const CellId h = std::uniform_int_distribution<int>(0, static_cast<int>(m.num_cells()) - 1)(rng);
      const auto t1 = m.segment_intersections(a, b, m.locate(a));
      const auto t2 = m.segment_intersections(a, b, h);
      ASSERT_EQ(t0.size(), t1.size());
      ASSERT_EQ(t0.size(), t2.size());
      for (std::size_t k = 0; k < t0.size(); ++k) {
        EXPECT_NEAR(t0[k], t1[k], 1e-12);
        EXPECT_NEAR(t0[k], t2[k], 1e-12);
      }
      // from the hole at z_tet outwards the first crossing is the concave sphere
      ASSERT_FALSE(t0.empty());
      // reversed segment gives mirrored parameters
      const auto tr = m.segment_intersections(b, a);
      ASSERT_EQ(tr.size(), t0.size());
      for (std::size_t k = 0; k < t0.size(); ++k) EXPECT_NEAR(tr[tr.size() - 1 - k], 1.0 - t0[k], 1e-10);
    }
  }
}
