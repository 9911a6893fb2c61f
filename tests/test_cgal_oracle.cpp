// CGAL::Skin_surface_3 as an independent oracle for SkinModel on real molecules.
//
// CGAL builds its own regular triangulation and (triangulated) mixed complex of the same skin balls;
// every TMC cell carries the quadric of its mixed cell (Skin_surface_quadratic_surface_3), whose
// value is (1 - s) times our f (vertex: (1-s)|v|^2 - s(1-s)w; edge/triangle/tetrahedron likewise,
// with c = s(1-s) r^2 = -s(1-s) w_X), and Skin_surface_base_3::sign(p, tmc_cell) its exact sign.
// We compare: the side of >= 10^5 random points, f and grad f, the mixed cell (simplex) holding
// each point, and the number of hidden balls.
#include <gtest/gtest.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Skin_surface_3.h>
#include <CGAL/Skin_surface_traits_3.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "skinmesh/io/read_molecule.hpp"
#include "skinmesh/surface/skin_model.hpp"

using skinmesh::surface::CellId;
using skinmesh::surface::SkinModel;
using skinmesh::surface::SkinParameters;
using skinmesh::surface::Vec3;

namespace {

const std::string kMoleculeDir = std::string(SKINMESH_SHARED_DIR) + "/data/molecules/";

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalTraits = CGAL::Skin_surface_traits_3<K>;
using CgalSkin = CGAL::Skin_surface_3<CgalTraits>;
using TMC = CgalSkin::TMC;
using Regular = CgalSkin::Regular;

// sorts the first n entries (n <= 4); a plain insertion sort (std::sort on std::array trips
// GCC 12's -Warray-bounds)
void sort_first(std::array<int, 4>& a, int n) {
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && a[j - 1] > a[j]; --j) std::swap(a[j - 1], a[j]);
}

struct Stats {
  long points = 0, agree = 0, excepted = 0, disagree = 0, excepted_uniform = 0;
  long value_compared = 0, value_bad = 0;
  long cell_compared = 0, cell_same = 0, cell_boundary = 0, cell_bad = 0, cell_octahedron = 0;
  double max_value_err = 0, max_grad_err = 0;
};

void run_oracle(const std::string& file, double probe, double s, int n_uniform, int n_near, std::uint64_t seed) {
  SCOPED_TRACE(file + " probe " + std::to_string(probe) + " s " + std::to_string(s));
  const auto t_start = std::chrono::steady_clock::now();
  const skinmesh::io::Molecule mol = skinmesh::io::read_molecule(kMoleculeDir + file);
  std::vector<Vec3> centers;
  for (const auto& p : mol.positions) centers.emplace_back(p[0], p[1], p[2]);
  SkinParameters prm;
  prm.probe = probe;
  prm.shrink = s;
  const SkinModel m(centers, mol.radii, prm);

  // CGAL with identical balls: weight R^2 = 2 (r + probe)^2 and grow_balls = false (grow_balls = true
  // would divide the weights by s).
  std::vector<CgalSkin::Weighted_point> wp;
  std::map<std::array<double, 3>, int> ball_of_point;
  for (std::size_t i = 0; i < m.num_balls(); ++i) {
    const Vec3 c = m.ball_center(i);
    const double R = m.ball_radius(i);
    wp.emplace_back(K::Point_3(c.x(), c.y(), c.z()), R * R);
    ball_of_point[{c.x(), c.y(), c.z()}] = static_cast<int>(i);
  }
  CgalSkin skin(wp.begin(), wp.end(), s, /*grow_balls=*/false);
  const double t_cgal = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  // hidden balls: CGAL keeps number_of_vertices() non-hidden finite vertices, 6 of them the octahedron
  const long cgal_hidden = static_cast<long>(m.num_balls()) + 6 - static_cast<long>(skin.regular().number_of_vertices());
  EXPECT_EQ(static_cast<long>(m.hidden_balls()), cgal_hidden);

  // our cells by sorted vertex set
  std::map<std::array<int, 4>, CellId> cell_of_simplex;
  for (CellId c = 0; c < static_cast<CellId>(m.num_cells()); ++c) {
    auto v = m.cell_vertices(c);
    sort_first(v, m.cell_dimension(c) + 1);
    cell_of_simplex[v] = c;
  }

  // points: uniform in the slightly enlarged bounding box, and close to the skin
  const auto bb = m.bounding_box();
  const Vec3 lo = bb[0] - Vec3::Constant(2.0), hi = bb[1] + Vec3::Constant(2.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y()), uz(lo.z(), hi.z());
  std::vector<Vec3> pts;
  std::vector<char> is_uniform;
  for (int i = 0; i < n_uniform; ++i) pts.emplace_back(ux(rng), uy(rng), uz(rng));
  is_uniform.assign(pts.size(), 1);
  {
    std::normal_distribution<double> g(0.0, 1.0);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    int made = 0;
    CellId hint = -1;
    while (made < n_near) {
      const Vec3 a(ux(rng), uy(rng), uz(rng));
      const Vec3 d = Vec3(g(rng), g(rng), g(rng)).normalized();
      const auto t = m.ray_intersection(a, d, 200.0, hint);
      if (!t) continue;
      const Vec3 x = a + *t * d;
      hint = m.locate(x, hint);
      for (int k = 0; k < 4 && made < n_near; ++k, ++made)
        pts.push_back(x + (std::pow(10.0, -1.0 - 7.0 * u01(rng))) * Vec3(g(rng), g(rng), g(rng)).normalized());
    }
    is_uniform.resize(pts.size(), 0);
  }
  // spatial order so that walks from the previous point are short
  std::vector<std::size_t> order(pts.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t ia, std::size_t ib) {
    const auto key = [](const Vec3& p) {
      return std::array<long, 3>{static_cast<long>(std::floor(p.x() / 3)), static_cast<long>(std::floor(p.y() / 3)),
                                 static_cast<long>(std::floor(p.z() / 3))};
    };
    const auto ka = key(pts[ia]), kb = key(pts[ib]);
    if (ka != kb) return ka < kb;
    return pts[ia].z() < pts[ib].z();
  });

  TMC& tmc = skin.triangulated_mixed_complex();
  TMC::Cell_handle ch;
  CellId hint = -1;
  Stats st;
  for (const std::size_t idx : order) {
    const Vec3& x = pts[idx];
    ++st.points;
    const CellId c = m.locate(x, hint);
    hint = c;
    const double f = m.value(x, c);
    const Vec3 g = m.gradient(x, c);
    const double dist = std::abs(f) / g.norm();
    const TMC::Point xq(x.x(), x.y(), x.z());
    ch = tmc.locate(xq, ch);
    ASSERT_FALSE(tmc.is_infinite(ch));
    const K::Point_3 xp(x.x(), x.y(), x.z());
    const CGAL::Sign sg = skin.sign(xp, ch);
    const bool ours_in = f < 0;
    if (dist < 1e-9) {
      ++st.excepted;
      if (is_uniform[idx]) ++st.excepted_uniform;
    } else if (sg != CGAL::ZERO && ours_in == (sg == CGAL::NEGATIVE)) {
      ++st.agree;
    } else {
      ++st.disagree;
      if (st.disagree < 10)
        ADD_FAILURE() << "side differs at " << x.transpose() << ": ours f = " << f << " (dist " << dist
                      << "), CGAL sign " << static_cast<int>(sg);
    }
    // CGAL's mixed cell of x
    const auto& sim = ch->info().first;
    std::array<int, 4> v{-1, -1, -1, -1};
    bool octa = false;
    std::vector<Regular::Vertex_handle> vh;
    switch (sim.dimension()) {
      case 0: vh.push_back(Regular::Vertex_handle(sim)); break;
      case 1: {
        const Regular::Edge e(sim);
        vh = {e.first->vertex(e.second), e.first->vertex(e.third)};
        break;
      }
      case 2: {
        const Regular::Facet fa(sim);
        for (int k = 1; k <= 3; ++k) vh.push_back(fa.first->vertex((fa.second + k) & 3));
        break;
      }
      case 3: {
        const Regular::Cell_handle cc(sim);
        for (int k = 0; k < 4; ++k) vh.push_back(cc->vertex(k));
        break;
      }
    }
    for (std::size_t k = 0; k < vh.size(); ++k) {
      const auto& p = vh[k]->point().point();
      const auto it = ball_of_point.find({CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())});
      if (it == ball_of_point.end()) octa = true; else v[k] = it->second;
    }
    if (octa) {
      ++st.cell_octahedron;
      continue;
    }
    sort_first(v, static_cast<int>(vh.size()));
    ++st.cell_compared;
    const int our_dim = m.cell_dimension(c);
    auto ov = m.cell_vertices(c);
    sort_first(ov, our_dim + 1);
    if (ov == v) {
      ++st.cell_same;
    } else {
      const auto it = cell_of_simplex.find(v);
      if (it != cell_of_simplex.end() && m.cell_contains(it->second, x, 1e-7)) {
        ++st.cell_boundary;  // on the common boundary of the two cells
      } else {
        ++st.cell_bad;
        if (st.cell_bad < 10)
          ADD_FAILURE() << "mixed cell differs at " << x.transpose() << ": ours dim " << our_dim << ", CGAL dim "
                        << sim.dimension() << (it == cell_of_simplex.end() ? " (simplex not among ours)" : "");
      }
    }
    // value and gradient of CGAL's quadric = (1 - s) times ours
    const double fc = ch->info().second->value(xp) / (1.0 - s);
    const K::Vector_3 gc = ch->info().second->gradient(xp);
    const Vec3 gcv = Vec3(gc.x(), gc.y(), gc.z()) / (1.0 - s);
    const double scale = 1.0 + g.squaredNorm() / 4;
    const double verr = std::abs(f - fc) / scale;
    const double gerr = (g - gcv).norm() / (1.0 + g.norm());
    st.max_value_err = std::max(st.max_value_err, verr);
    st.max_grad_err = std::max(st.max_grad_err, gerr);
    ++st.value_compared;
    if (verr > 1e-9 || gerr > 1e-8) {
      ++st.value_bad;
      if (st.value_bad < 10)
        ADD_FAILURE() << "value differs at " << x.transpose() << ": ours " << f << " CGAL " << fc << " gradient "
                      << g.transpose() << " vs " << gcv.transpose();
    }
  }
  const double t_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::cout << file << " probe " << probe << " s " << s << " (" << m.num_balls() << " balls, " << m.hidden_balls()
            << " hidden): " << st.points << " points (" << n_uniform << " uniform, " << n_near
            << " near the skin), " << st.agree << " agree, " << st.disagree << " disagree, " << st.excepted
            << " excepted (|f|/|grad f| < 1e-9 A; " << st.excepted_uniform << " of them uniform)\n"
            << "  mixed cell: " << st.cell_compared << " compared, " << st.cell_same << " same, " << st.cell_boundary
            << " on a shared boundary, " << st.cell_bad << " different, " << st.cell_octahedron
            << " in CGAL cells of its bounding octahedron\n"
            << "  f and grad f vs CGAL's quadric: " << st.value_compared << " compared, " << st.value_bad
            << " off; max rel errors " << st.max_value_err << ", " << st.max_grad_err << "\n"
            << "  CGAL construction " << t_cgal << " s, total " << t_total << " s\n";
  EXPECT_EQ(st.disagree, 0);
  EXPECT_EQ(st.agree + st.excepted, st.points);
  EXPECT_LT(st.excepted_uniform, n_uniform / 10000 + 1);
  EXPECT_EQ(st.cell_bad, 0);
  EXPECT_EQ(st.value_bad, 0);
  EXPECT_GT(st.cell_compared, st.points * 9 / 10);
  EXPECT_GE(st.points, n_uniform + n_near);
}

}  // namespace

TEST(CgalOracle, LysozymeProbe14) { run_oracle("2lzt.pqr", 1.4, 0.5, 100000, 20000, 11); }
TEST(CgalOracle, LysozymeProbe0) { run_oracle("2lzt.pqr", 0.0, 0.5, 100000, 20000, 12); }
TEST(CgalOracle, Protein1a63Probe14) { run_oracle("1a63.pqr", 1.4, 0.5, 100000, 20000, 13); }
TEST(CgalOracle, Protein1a63Probe0) { run_oracle("1a63.pqr", 0.0, 0.5, 30000, 10000, 14); }
TEST(CgalOracle, LysozymeOtherShrinkFactors) {
  run_oracle("2lzt.pqr", 1.4, 0.3, 30000, 10000, 15);
  run_oracle("2lzt.pqr", 0.0, 0.7, 30000, 10000, 16);
}
