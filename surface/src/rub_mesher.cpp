// Algorithm 1, DeloneSkinMesh: per shell, seed a small triangle at the shell's seed point, then
// pop front edges, place a new sample for each, update the Delaunay triangulation and the
// candidate triangles, until the front is empty. Finally the candidates of the epsilon-sampling
// (restricted Delaunay triangles) are the mesh.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "rub_blocks.hpp"
#include "skinmesh/surface/rub_limits.hpp"

namespace skinmesh::surface {

void validate(const RubParameters& p) {
  if (!(p.epsilon > 0.0 && p.epsilon < kMaxEpsilon))
    throw std::invalid_argument("epsilon must satisfy 0 < epsilon < " + bound_text(kMaxEpsilon) +
                                " (homeomorphism theorem), got " + std::to_string(p.epsilon));
  if (!(p.gamma > 0.0 && p.gamma <= p.epsilon / (1.0 + p.epsilon) + 1e-12)) {
    const RubParameters defaults;
    char text[300];
    std::snprintf(text, sizeof text,
                  "gamma must satisfy 0 < gamma <= epsilon/(1+epsilon) = %g for epsilon %g (sampling theorem), got "
                  "%g: lower gamma with epsilon (the defaults, %g and %g, keep gamma = %.3g epsilon)",
                  p.epsilon / (1.0 + p.epsilon), p.epsilon, p.gamma, defaults.epsilon, defaults.gamma,
                  defaults.gamma / defaults.epsilon);
    throw std::invalid_argument(text);
  }
  if (!(p.scaffold_clearance >= kMinScaffoldClearance && p.scaffold_clearance <= kMaxScaffoldClearance))
    throw std::invalid_argument("scaffold clearance must satisfy " + bound_text(kMinScaffoldClearance) +
                                " <= clearance <= " + bound_text(kMaxScaffoldClearance) + ", got " +
                                std::to_string(p.scaffold_clearance));
  if (!(p.placement_factor > kMinPlacementFactor && p.placement_factor <= kMaxPlacementFactor))
    throw std::invalid_argument("placement factor must satisfy " + bound_text(kMinPlacementFactor) + " < factor <= " +
                                bound_text(kMaxPlacementFactor) + ", got " + std::to_string(p.placement_factor));
  if (p.block_axes < 1 || p.block_axes > 3)
    throw std::invalid_argument("block axes must be 1, 2 or 3, got " + std::to_string(p.block_axes));
}

namespace rub {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Eight far points around the molecule keep the triangulation three-dimensional from the first
// sample on and every sample facet between two finite cells.
void insert_far_points(State& st) {
  const auto box = st.skin.bounding_box();
  const Vec3 c = 0.5 * (box[0] + box[1]);
  const double r = 10.0 * (box[1] - box[0]).norm() + 10.0;
  for (int i = 0; i < 8; ++i) {
    const Vec3 p = c + r * Vec3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
    st.far_vertices[i] = st.dt.insert(point(p));
    st.far_vertices[i]->info() = kFarCorner;
  }
}

// A mixed cell whose weight w_X vanishes carries a cone, not a hyperboloid, when its focus lies in
// the cell: the skin is singular there (two balls touching tangentially, or a void shrunk to a
// point), rho is 0 and no epsilon-sampling exists. Report it instead of meshing nonsense.
void check_skin_is_smooth(const SkinModel& skin) {
  for (int k = 1; k <= 3; ++k) {
    const std::size_t first = k == 1 ? skin.num_cells(0) : k == 2 ? skin.num_cells(0) + skin.num_cells(1)
                                                                   : skin.num_cells() - skin.num_cells(3);
    for (std::size_t i = 0; i < skin.num_cells(k); ++i) {
      const CellId c = static_cast<CellId>(first + i);
      const auto v = skin.cell_vertices(c);
      double w_scale = 0;
      for (int j = 0; j <= k; ++j) w_scale = std::max(w_scale, std::pow(skin.ball_radius(v[j]), 2));
      if (std::abs(skin.cell_weight(c)) > 1e-10 * w_scale) continue;
      const Vec3 z = skin.cell_focus(c);
      if (!skin.cell_contains(c, z, 1e-9)) continue;
      std::string balls;
      for (int j = 0; j <= k; ++j) balls += (j ? ", " : "") + std::to_string(v[j]);
      throw std::runtime_error("the skin surface is singular at (" + std::to_string(z.x()) + ", " + std::to_string(z.y()) +
                               ", " + std::to_string(z.z()) + "): balls " + balls +
                               " meet in a single point (zero-width neck), so it has no epsilon-sampling; "
                               "change the probe or a radius slightly");
    }
  }
}

// Algorithm 1's loop over the shells: the samples, their triangulation and the candidates.
void sample_skin(State& st, const SkinTopology& topology, const ScaffoldPoints* scaffold,
                 std::vector<std::string>& warnings) {
  start_triangulation(st, scaffold);
  const std::size_t bound = insertion_bound(st.skin, st.params);
  const std::size_t n_shells = topology.shells.size();
  for (std::size_t i = 0; i < n_shells; ++i) {
    st.current_shell = static_cast<int>(i);
    const Shell& shell = topology.shells[i];
    if (shell.seed_cell >= 0 && seed_triangle(st, shell.seed, st.skin.locate(shell.seed, shell.seed_cell)))
      ++st.stats.seeds;
    else
      warnings.push_back("shell " + std::to_string(i) + (shell.cavity ? " (cavity)" : "") +
                         ": no seed triangle (no seed point, or its seed lies in another shell's gamma-balls); "
                         "the shell is missing from the mesh");
    std::function<void()> progress;
    if (st.params.progress) progress = [&st, i, n_shells] { st.params.progress(st.samples.pos.size(), i, n_shells); };
    advance_front(st, bound, Window{}, progress);
  }
}

}  // namespace

// Upper bound on insertions: empty gamma-balls make the samples gamma rho-separated, so a shell
// of area A holds at most about A / (pi (gamma rho / 2)^2) of them. The area is bounded by the
// skin spheres' areas and rho from below by a quarter of the smallest sphere patch radius.
std::size_t insertion_bound(const SkinModel& skin, const RubParameters& params) {
  if (params.max_insertions) return params.max_insertions;
  double area = 0, r_min = HUGE_VAL;
  for (std::size_t i = 0; i < skin.num_balls(); ++i) {
    const double r = patch_radius(skin, i);
    area += 4.0 * M_PI * r * r;
    r_min = std::min(r_min, r);
  }
  const double rho_lo = 0.25 * r_min;
  return static_cast<std::size_t>(4.0 * area / (M_PI * std::pow(0.5 * params.gamma * rho_lo, 2))) + 10000;
}

void start_triangulation(State& st, const ScaffoldPoints* scaffold, const std::function<bool(const Vec3&)>& keep) {
  const SkinModel& skin = st.skin;
  // Grid cells as wide as the largest gamma-ball search on sphere patches: at most 8 cells a query.
  double r_max = 0;
  for (std::size_t i = 0; i < skin.num_balls(); ++i) r_max = std::max(r_max, patch_radius(skin, i));
  st.samples.grid.reset(1.01 * st.params.gamma * r_max / (1.0 - st.params.gamma));
  st.samples.lipschitz_rho = skin.parameters().shrink == 0.5;
  insert_far_points(st);
  if (scaffold) insert_scaffold(st, *scaffold, keep);
}

// Seed triangle: the seed and two points a short step away in its tangent plane, projected.
// Its side L must exceed gamma rho (empty gamma-balls) while its circumradius L/sqrt 3 stays below
// epsilon/(1-epsilon) rho (a candidate): L is the geometric mean of the two bounds, each taken
// with a margin for rho changing by up to L across the triangle (rho is 1-Lipschitz).
bool seed_triangle(State& st, const Vec3& seed, CellId c0) {
  const SkinModel& skin = st.skin;
  const double rho0 = skin.local_length_scale(seed, c0);
  if (st.samples.in_union_of_balls(seed, rho0, st.params.gamma)) return false;
  const Vec3 n = skin.normal(seed, c0);
  const Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
  const double eps = st.params.epsilon;
  const double lo = 1.1 * st.params.gamma, hi = 0.9 * std::sqrt(3.0) * eps / (1.0 - eps);
  const double side = std::sqrt(lo * hi) / (1.0 + 0.5 * std::sqrt(lo * hi)) * rho0;
  DT::Cell_handle hint = DT::Cell_handle();
  DT::Vertex_handle v0 = insert_sample(st, seed, c0, hint);
  if (v0 == DT::Vertex_handle()) return false;
  for (int k = 0; k <= 1; ++k) {
    const double ang = k * M_PI / 3.0;  // 0 and 60 degrees: an equilateral triangle with the seed
    const Vec3 q = seed + side * (std::cos(ang) * t1 + std::sin(ang) * t2);
    CellId c = c0;
    const auto p = skin.project_along(q, n, rho0, &c);
    if (!p) continue;
    const double rho = skin.local_length_scale(*p, c);
    if (st.samples.in_union_of_balls(*p, rho, st.params.gamma)) continue;
    insert_sample(st, *p, c, v0->cell());
  }
  return true;
}

bool advance_front(State& st, std::size_t bound, const Window& window, const std::function<void()>& progress) {
  while (!st.front.empty()) {
    const EdgeKey e = st.front.front();
    st.front.pop_front();
    if (!is_front_edge(st, e)) continue;
    ++st.stats.front_edges_processed;
    Vec3 v;
    CellId vc;
    if (!locate_new_point(st, e, v, vc)) {
      ++st.stats.rejected_points;
      continue;
    }
    if (!window.contains(v)) {
      // Skin unsampled beyond reach shows as a front the block itself advanced to it: an edge
      // with a sample inside the window. An edge of the neighbours' samples alone is theirs (near
      // the halo's cut the block's triangulation may see a front that the full one closes).
      const bool own_edge = window.contains(st.samples.pos[edge_a(e)]) || window.contains(st.samples.pos[edge_b(e)]);
      if (own_edge && window.alarms(v)) {
        if (!st.record_overflow) {
          st.front.push_front(e);  // placed once the caller has widened the window
          return false;
        }
        st.overflow_points.push_back(v);
      }
      continue;  // another block's to place
    }
    // The new sample continues the shell of its front edge.
    st.current_shell = st.samples.shell[edge_a(e)];
    const auto t0 = Clock::now();
    insert_sample(st, v, vc, st.samples.vertex[edge_a(e)]->cell());
    st.stats.seconds_delaunay += seconds_since(t0);
    if (++st.stats.insertions > bound)
      throw std::runtime_error("RUB mesher: more than " + std::to_string(bound) +
                               " sample insertions (the bound from the skin area and gamma); the front did not "
                               "close, which points to a degenerate skin (e.g. a pinched neck with rho near 0)");
    if (progress && st.stats.insertions % 4096 == 0) progress();
  }
  return true;
}

}  // namespace rub

namespace rub {
namespace {

// The whole skin in one triangulation (Algorithm 1 as the paper gives it), with the retained
// triangulation when asked for.
MeshedSamples mesh_serially(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                            RubResult& res) {
  auto state = std::make_unique<State>(skin, params);
  MeshedSamples out;
  bool scaffold_dropped = false;
  const auto t_start = Clock::now();
  std::optional<ScaffoldPoints> scaffold;
  if (params.scaffold) scaffold = scaffold_points(skin);
  try {
    sample_skin(*state, topology, scaffold ? &*scaffold : nullptr, out.warnings);
  } catch (const ScaffoldConflict&) {
    // A sample came too close to an atom centre: the scaffold could have changed a decision,
    // so the whole sampling is redone without it (same mesh as with params.scaffold = false).
    scaffold_dropped = true;
    state = std::make_unique<State>(skin, params);
    out.warnings.clear();
    sample_skin(*state, topology, nullptr, out.warnings);
  }
  scaffold.reset();
  State& st = *state;
  st.stats.scaffold_points = st.scaffold.pos.size();
  st.stats.scaffold_dropped = scaffold_dropped;
  st.stats.seconds_meshing = seconds_since(t_start);
  // Clean-up: the restricted Delaunay triangles of the final epsilon-sampling are the mesh.
  // The retained triangulation comes out of the clean-up's pass over the cells: samples first,
  // then the scaffold points.
  const auto t_clean = Clock::now();
  if (params.retain_triangulation) {
    res.delaunay.tetrahedra.reserve(st.dt.number_of_cells());
    res.delaunay.scaffold_points = st.scaffold.pos;
    for (const auto& v : st.far_vertices) res.delaunay.far_points.push_back(vec(v->point()));
  }
  {
    const auto restricted =
        restricted_delaunay_triangles(st, params.retain_triangulation ? &res.delaunay.tetrahedra : nullptr);
    out.triangles.reserve(restricted.size());
    for (const auto& [key, flipped] : restricted)
      out.triangles.push_back(flipped ? std::array<int, 3>{key[0], key[2], key[1]} : std::array<int, 3>{key[0], key[1], key[2]});
  }
  // The samples are not needed after the clean-up: moved, not copied.
  out.pos = std::move(st.samples.pos);
  out.normal = std::move(st.samples.normal);
  out.rho = std::move(st.samples.rho);
  out.shell = std::move(st.samples.shell);
  st.stats.seconds_cleanup = seconds_since(t_clean);
  res.stats = st.stats;
  return out;
}

// The theory promises a closed mesh per shell; say so when this sampling did not deliver one.
// Edges are counted in passes over ranges of their lower vertex, at most kEdgesPerPass at a time:
// all 470 million edge uses of 3j6r at once would add 3.7 GB to the peak.
constexpr std::size_t kEdgesPerPass = std::size_t(1) << 25;

void check_shells_closed(const SurfaceMesh& m, std::size_t n_shells, std::vector<std::string>& warnings) {
  std::vector<std::size_t> shell_triangles(n_shells, 0), shell_boundary(n_shells, 0);
  for (std::size_t t = 0; t < m.triangles.size(); ++t) ++shell_triangles[m.triangle_shell[t]];
  const std::size_t uses = 3 * m.triangles.size(), n = m.vertices.size();
  const std::size_t passes = std::max<std::size_t>(1, (uses + kEdgesPerPass - 1) / kEdgesPerPass);
  const std::size_t span = (n + passes - 1) / passes;
  std::vector<EdgeKey> edges;  // sorted, each edge's uses are a run
  edges.reserve(std::min(uses, 2 * kEdgesPerPass));
  for (std::size_t lo = 0; lo < n; lo += span) {
    const std::size_t hi = std::min(n, lo + span);
    edges.clear();
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) {
        const EdgeKey e = edge_key(t[k], t[(k + 1) % 3]);
        if (static_cast<std::size_t>(edge_a(e)) >= lo && static_cast<std::size_t>(edge_a(e)) < hi) edges.push_back(e);
      }
    std::sort(edges.begin(), edges.end());
    for (std::size_t i = 0, j = 0; i < edges.size(); i = j) {
      while (j < edges.size() && edges[j] == edges[i]) ++j;
      if (j - i != 2) ++shell_boundary[m.vertex_shell[edge_a(edges[i])]];
    }
  }
  for (std::size_t i = 0; i < n_shells; ++i) {
    if (shell_triangles[i] == 0)
      warnings.push_back("shell " + std::to_string(i) + ": no triangles");
    else if (shell_boundary[i] > 0)
      warnings.push_back("shell " + std::to_string(i) + ": " + std::to_string(shell_boundary[i]) +
                         " edges not shared by exactly two triangles (mesh not closed)");
  }
}

// The mesh of the samples' restricted Delaunay triangles, with a warning for each shell that is
// not closed; ms is emptied.
void assemble_mesh(MeshedSamples& ms, const SkinTopology& topology, RubResult& res) {
  const auto t0 = Clock::now();
  SurfaceMesh& m = res.mesh;
  m.vertices = std::move(ms.pos);
  m.normals = std::move(ms.normal);
  m.local_length_scale = std::move(ms.rho);
  m.vertex_shell = std::move(ms.shell);
  m.shells = topology.shells;
  m.triangles = std::move(ms.triangles);
  m.triangle_shell.reserve(m.triangles.size());
  for (const auto& t : m.triangles) m.triangle_shell.push_back(m.vertex_shell[t[0]]);
  check_shells_closed(m, topology.shells.size(), ms.warnings);
  res.warnings = std::move(ms.warnings);
  res.stats.seconds_cleanup += seconds_since(t0);
}

}  // namespace
}  // namespace rub

namespace rub {

void check_mesher_input(const SkinModel& skin, const RubParameters& params) {
  validate(params);
  if (!skin.num_balls()) throw std::invalid_argument("RUB mesher: the skin has no balls");
  check_skin_is_smooth(skin);
}

RubResult mesh_or_fall_back(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                            const BlockLayout& layout, const std::function<MeshedSamples(RubStats&)>& in_blocks) {
  std::string failure;  // why the blocks' mesh was not kept
  if (layout.size() > 1) {
    try {
      RubResult res;
      MeshedSamples ms = in_blocks(res.stats);
      assemble_mesh(ms, topology, res);
      if (res.warnings.empty()) return res;
      failure = "left a shell open (" + res.warnings.front() + ")";
    } catch (const BlockOverflow&) {
      failure = "found skin left unsampled farther from a block than the blocks allow";
    }
  }
  // One triangulation; after blocks whose result would not be the closed mesh the theory
  // promises, the whole skin again, where it fits.
  if (!failure.empty() && params.max_fallback_samples > 0) {
    const double samples = estimate_samples(skin, params);
    if (samples > params.max_fallback_samples)
      throw std::runtime_error("RUB mesher: meshing in " + std::to_string(layout.size()) + " blocks " + failure +
                               "; one triangulation of the whole skin (about " + std::to_string(std::lround(samples)) +
                               " samples) would not fit in memory (at most " +
                               std::to_string(std::lround(params.max_fallback_samples)) + ")");
  }
  RubResult res;
  MeshedSamples ms = mesh_serially(skin, topology, params, res);
  assemble_mesh(ms, topology, res);
  if (!failure.empty())
    res.warnings.insert(res.warnings.begin(), "meshing in " + std::to_string(layout.size()) + " blocks " +
                                                  failure + "; meshed again in one triangulation");
  return res;
}

}  // namespace rub

RubResult rub_mesh(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params) {
  using namespace rub;
  check_mesher_input(skin, params);
  const BlockLayout layout = choose_blocks(skin, topology, params);
  return mesh_or_fall_back(skin, topology, params, layout,
                           [&](RubStats& stats) { return mesh_in_blocks(skin, topology, params, layout, stats); });
}

}  // namespace skinmesh::surface
