// Scaffold (an addition to the paper's Section 3.4): the atom centres and a coarse lattice in
// the solvent are put into the triangulation before the first sample. Without them the body,
// the solvent and the space beyond the front are spanned by large tetrahedra whose circumspheres
// hold many later samples, so each insertion carves a wide conflict region (55 cells on average
// on actin-dimer; 23 for the same points inserted in bulk); with them it is about 25.
//
// They change nothing the mesher decides while every sample a keeps |a q| > 0.6 rho(a) from every
// scaffold point q. Every Delaunay ball the mesher asks about passes through a sample a of its
// triangle and has radius r <= sqrt((eps/(1-eps))^2 + eps^2) rho_abc < 0.285 rho(a) (the clean-up's
// wide window; the candidates' window is narrower), so it lies in the ball of radius 2r < 0.57
// rho(a) around a, which holds no scaffold point: each such ball is empty of the scaffold, the
// Voronoi edges inside the windows are those of the samples alone, and so are the candidates, the
// front and the restricted Delaunay triangulation. A sample that breaks the clearance throws
// ScaffoldConflict and the mesher starts over without the scaffold.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include <CGAL/spatial_sort.h>
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tsl/robin_set.h>

#include "rub_state.hpp"

namespace skinmesh::surface::rub {

namespace {

constexpr double kGuaranteedClearance = 0.6;  // what the guarantee above needs

// The scaffold points likely to keep their clearance: atom centres, then solvent lattice points.
// Centre i lies at least D_i = max_j (r_j - |c_i c_j|) inside the body (r_j the sphere-patch
// radii; the body holds every such ball), and the skin near it has rho about the patch radii of
// the overlapping balls, so a centre with D_i below 0.6 (plus a margin) times the largest of
// those radii is left out: typically a hydrogen whose centre sits near the surface of its heavy
// atom's ball (probe 0). A guess only; check_scaffold_clearance is what guarantees the result.
std::vector<Point> scaffold_candidates(const SkinModel& skin, double clearance, double& r_max) {
  const std::size_t n = skin.num_balls();
  std::vector<Vec3> c(n);
  std::vector<double> r(n);
  r_max = 0;
  for (std::size_t i = 0; i < n; ++i) {
    c[i] = skin.ball_center(i);
    r[i] = patch_radius(skin, i);
    r_max = std::max(r_max, r[i]);
  }
  HashGrid balls(std::max(2.0 * r_max, 1e-3));
  for (std::size_t i = 0; i < n; ++i) balls.insert(static_cast<int>(i), c[i]);
  std::vector<char> deep(n, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      double depth = r[i], r_near = r[i];
      balls.visit(c[i], r[i] + r_max, [&](int j) {
        const double d = (c[j] - c[i]).norm();
        if (d < r[i] + r[j]) {
          depth = std::max(depth, r[j] - d);
          r_near = std::max(r_near, r[j]);
        }
        return false;
      });
      deep[i] = depth > 1.1 * clearance * r_near;
    }
  });
  std::vector<Point> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (deep[i]) out.push_back(point(c[i]));
  // Solvent side: lattice points (spacing r_max) between 0.7 and 1.7 r_max outside every skin
  // ball. The body lies in the union of the unshrunk balls (a convex combination's power
  // distance is the combination of the balls'), so these keep 0.7 r_max from the skin. On
  // actin-dimer they take the mean conflict region from 32 to 25 cells.
  const double step = r_max, near = 0.7 * r_max, far = near + r_max;
  const auto box = skin.bounding_box();
  const Vec3 lo = box[0] - Vec3::Constant(far);
  // Only the lattice points within far of some ball can be in the band, and those lie in the
  // bricks (kBrick^3 lattice points) that the balls' reach boxes touch: the bricks are listed
  // around each ball (not over the whole box, which for two atoms 1e6 A apart holds 1e12
  // points), each once, and their points tested in parallel (a point of a brick beyond every
  // reach box is farther than far from the skin balls and fails the test); the points kept are
  // put in the order of the box scan (i, j, k) for a deterministic result.
  using Index = std::array<std::int64_t, 3>;
  struct IndexHash {
    std::size_t operator()(const Index& x) const noexcept {
      return static_cast<std::size_t>(mix64(static_cast<std::uint64_t>(x[0]) ^ mix64(static_cast<std::uint64_t>(x[1]) ^ mix64(static_cast<std::uint64_t>(x[2])))));
    }
  };
  constexpr std::int64_t kBrick = 4;
  tsl::robin_set<Index, IndexHash> touched;
  for (std::size_t b = 0; b < n; ++b) {
    const double reach = skin.ball_radius(b) + far;
    Index first{}, last{};
    for (int a = 0; a < 3; ++a) {
      first[a] = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil((c[b][a] - reach - lo[a]) / step))) / kBrick;
      last[a] = static_cast<std::int64_t>(std::floor((c[b][a] + reach - lo[a]) / step)) / kBrick;
    }
    for (std::int64_t i = first[0]; i <= last[0]; ++i)
      for (std::int64_t j = first[1]; j <= last[1]; ++j)
        for (std::int64_t k = first[2]; k <= last[2]; ++k) touched.insert(Index{i, j, k});
  }
  const std::vector<Index> bricks(touched.begin(), touched.end());
  touched = {};
  tbb::combinable<std::vector<Index>> kept_by_thread;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, bricks.size(), 64), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<Index>& mine = kept_by_thread.local();
    for (std::size_t t = range.begin(); t != range.end(); ++t)
      for (std::int64_t i = bricks[t][0] * kBrick; i < (bricks[t][0] + 1) * kBrick; ++i)
        for (std::int64_t j = bricks[t][1] * kBrick; j < (bricks[t][1] + 1) * kBrick; ++j)
          for (std::int64_t k = bricks[t][2] * kBrick; k < (bricks[t][2] + 1) * kBrick; ++k) {
            const Vec3 q = lo + step * Vec3(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
            double gap = HUGE_VAL;  // distance outside the nearest skin ball
            balls.visit(q, far + std::sqrt(2.0) * r_max, [&](int d) {
              gap = std::min(gap, (c[d] - q).norm() - skin.ball_radius(d));
              return gap < near;  // inside the band's inner edge: rejected, stop looking
            });
            if (gap >= near && gap <= far) mine.push_back({i, j, k});
          }
  });
  std::vector<Index> kept;
  kept_by_thread.combine_each([&](const std::vector<Index>& v) { kept.insert(kept.end(), v.begin(), v.end()); });
  std::sort(kept.begin(), kept.end());
  for (const auto& [i, j, k] : kept)
    out.push_back(point(lo + step * Vec3(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k))));
  return out;
}

}  // namespace

ScaffoldPoints scaffold_points(const SkinModel& skin) {
  // The guarantee's clearance, not params.scaffold_clearance: a larger one is a stricter check only.
  ScaffoldPoints sc;
  sc.points = scaffold_candidates(skin, kGuaranteedClearance, sc.r_max);
  // Spatially sorted (CGAL's Hilbert sort is deterministic) so each insertion starts next to the last.
  CGAL::spatial_sort(sc.points.begin(), sc.points.end());
  return sc;
}

void insert_scaffold(State& st, const ScaffoldPoints& scaffold, const std::function<bool(const Vec3&)>& keep) {
  Scaffold& sc = st.scaffold;
  sc.grid.reset(std::max(kGuaranteedClearance * scaffold.r_max, 1e-3));
  DT::Cell_handle hint;
  for (const Point& p : scaffold.points) {
    if (keep && !keep(vec(p))) continue;
    const std::size_t before = st.dt.number_of_vertices();
    const DT::Vertex_handle v = st.dt.insert(p, hint);
    hint = v->cell();
    if (st.dt.number_of_vertices() == before) continue;  // a centre given twice
    const int k = static_cast<int>(sc.pos.size());
    v->info() = scaffold_info(k);
    sc.pos.push_back(vec(p));
    sc.grid.insert(k, sc.pos.back());
  }
}

void check_scaffold_clearance(const State& st, const Vec3& x, double rho) {
  const Scaffold& sc = st.scaffold;
  if (sc.pos.empty()) return;
  const double reach = st.params.scaffold_clearance * rho;
  if (sc.grid.visit(x, reach, [&](int k) { return (sc.pos[k] - x).squaredNorm() <= reach * reach; }))
    throw ScaffoldConflict{};
}

}  // namespace skinmesh::surface::rub
