// Meshing in blocks: the skin is cut into slabs along its longest axis and each slab is sampled
// in its own Delaunay triangulation, so that the slabs can be meshed concurrently and only the
// triangulations of the slabs being meshed are held at a time.
//
// Phase 1, the even slabs: each seeds the shells where its probes meet the skin (shell_points)
// and advances the front inside the slab only; an odd slab lies between any two of them, so
// none sees another's samples. Phase 2, the odd slabs: each first inserts its neighbours'
// samples within `halo` of it (recomputing their candidate triangles, whose front edges are
// where the neighbours stopped), then advances that front and its own seeds, placing samples up
// to `reach` beyond its slab: that closes the seams and whatever the neighbours left near their
// edges (narrow reach first, the wide one when a placement falls beyond it). Phase 3, every
// slab: the restricted Delaunay triangles of the final samples, each triangle computed by the
// one slab that holds its lowest-numbered vertex, in a triangulation of the samples within
// `triangle_halo` of the slab.
//
// Every decision about a place depends only on the samples within 0.57 rho of it (the radius
// bound of rub_scaffold.cpp; the gamma-ball test reaches less far), and halo - reach exceeds
// the largest rho: each block decides as one triangulation of all samples would. Each block's
// result is a function of the slabs alone, so the mesh is the same for any thread count.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include <CGAL/spatial_sort.h>
#include <CGAL/Spatial_sort_traits_adapter_3.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "rub_state.hpp"

namespace skinmesh::surface::rub {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Slabs of about this many samples (estimate_samples) each, where the skin is wide enough.
constexpr double kBlockSamples = 200000;

// What one slab's sampling produced: its own samples (not the neighbours' it inserted).
struct BlockSamples {
  std::vector<Vec3> pos, normal;
  std::vector<double> rho;
  std::vector<CellId> cell;
  std::vector<int> shell;
  RubStats stats;
  std::size_t cells = 0;  // of its triangulation at the end
  int overflow_sides = 0;  // skin left unsampled beyond the wide reach: 1 below the slab, 2 above
};

// Neighbour samples in spatial order, with where they came from.
struct HaloSample {
  Point p;
  const BlockSamples* from;
  int index;
};

// The position of a halo sample, for CGAL's spatial sort.
struct HaloPointMap {
  using key_type = HaloSample;
  using value_type = Point;
  using reference = const Point&;
  using category = boost::readable_property_map_tag;
  friend reference get(const HaloPointMap&, const HaloSample& h) { return h.p; }
};

// Serialises the caller's progress callback across the blocks' threads.
class BlockProgress {
 public:
  BlockProgress(const RubParameters& params, std::size_t blocks) : params_(params), blocks_(blocks) {}
  void samples_added(std::size_t n) { samples_ += n; }
  void report() {
    if (!params_.progress) return;
    std::lock_guard<std::mutex> lock(mutex_);
    params_.progress(samples_.load(), done_.load(), blocks_);
  }
  void block_done() { ++done_; }

 private:
  const RubParameters& params_;
  std::size_t blocks_;
  std::atomic<std::size_t> samples_{0}, done_{0};
  std::mutex mutex_;
};

// How a block run treats its slab: the first sampling (seeded, overflow raises BlockOverflow),
// the same with the wide reach (overflow recorded), or a repair (no seeds, overflow recorded).
struct BlockRun {
  const BlockLayout::Reach* far;
  bool seeds = true;
  bool record_overflow = false;
};

// Samples one slab: the neighbours' samples first (phase 2 and repairs, where the slab's own are
// among them), then the front they leave, then the slab's own seeds. Returns the new samples
// only. Throws ScaffoldConflict as the serial mesher does.
BlockSamples sample_block(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                          const BlockLayout& layout, std::size_t b, const BlockRun& run,
                          const ScaffoldPoints* scaffold, const std::vector<const BlockSamples*>& neighbours,
                          BlockProgress& progress) {
  const BlockLayout::Reach& far = *run.far;
  const Slab& slab = layout.slabs[b];
  const bool second_phase = !neighbours.empty();
  const double reach = second_phase ? far.reach : 0.0;
  // Beyond reach and short of the halo's last stretch (where its cut leaves front edges of its
  // own), a placement means a neighbour left skin unsampled deeper than reach.
  const double alarm = second_phase ? far.alarm : 0.0;
  const Window window{layout.axis, slab.lo - reach, slab.hi + reach, slab.lo - alarm, slab.hi + alarm};
  const Window seen{layout.axis, slab.lo - far.halo, slab.hi + far.halo};
  State st(skin, params);
  st.record_overflow = run.record_overflow;
  start_triangulation(st, scaffold, [&](const Vec3& p) { return seen.contains(p); });
  const std::size_t bound = insertion_bound(skin, params);
  std::size_t reported = 0;
  const std::function<void()> report = [&] {
    progress.samples_added(st.samples.pos.size() - reported);
    reported = st.samples.pos.size();
    progress.report();
  };

  std::vector<HaloSample> halo;
  for (const BlockSamples* nb : neighbours)
    for (std::size_t i = 0; i < nb->pos.size(); ++i)
      if (seen.contains(nb->pos[i])) halo.push_back({point(nb->pos[i]), nb, static_cast<int>(i)});
  CGAL::spatial_sort(halo.begin(), halo.end(), CGAL::Spatial_sort_traits_adapter_3<K, HaloPointMap>());
  DT::Cell_handle hint;
  for (const HaloSample& h : halo) {
    st.current_shell = h.from->shell[h.index];
    const DT::Vertex_handle v = insert_sample(st, h.from->pos[h.index], h.from->cell[h.index], hint);
    if (v != DT::Vertex_handle()) hint = v->cell();
  }
  const std::size_t n_halo = st.samples.pos.size();
  reported = n_halo;  // the neighbours counted them
  st.stats.halo_insertions = n_halo;
  advance_front(st, bound, window, report);

  // Seeds: each shell's own seed when it lies here, then the probes' crossings.
  std::vector<ShellPoint> seeds;
  for (std::size_t i = 0; i < topology.shells.size() && run.seeds; ++i) {
    const Shell& shell = topology.shells[i];
    if (shell.seed_cell >= 0 && window.contains(shell.seed))
      seeds.push_back({shell.seed, skin.locate(shell.seed, shell.seed_cell), static_cast<int>(i)});
  }
  if (run.seeds)
    for (const ShellPoint& sp : shell_points(skin, topology, layout.axis, window.lo - far.halo, window.hi + far.halo))
      if (window.contains(sp.point)) seeds.push_back(sp);
  for (const ShellPoint& sp : seeds) {
    st.current_shell = sp.shell;
    if (seed_triangle(st, sp.point, sp.cell)) ++st.stats.seeds;
    advance_front(st, bound, window, report);
  }
  report();
  BlockSamples out;
  Samples& s = st.samples;
  out.pos.assign(s.pos.begin() + n_halo, s.pos.end());
  out.normal.assign(s.normal.begin() + n_halo, s.normal.end());
  out.rho.assign(s.rho.begin() + n_halo, s.rho.end());
  out.cell.assign(s.cell.begin() + n_halo, s.cell.end());
  out.shell.assign(s.shell.begin() + n_halo, s.shell.end());
  st.stats.scaffold_points = st.scaffold.pos.size();
  out.stats = st.stats;
  out.cells = st.dt.number_of_cells();
  out.overflow_sides = st.overflow_sides;
  return out;
}

// sample_block with the scaffold, or without it when a sample came too close to a scaffold
// point (as the serial mesher falls back). A first sampling takes the narrow reach, or the wide
// one when the narrow one overflows; a repair (repair = true) takes the wide one at once.
BlockSamples sample_block_safely(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                                 const BlockLayout& layout, std::size_t b, const ScaffoldPoints* scaffold,
                                 const std::vector<const BlockSamples*>& neighbours, BlockProgress& progress,
                                 bool repair = false) {
  const auto sample = [&](const BlockRun& run) {
    try {
      return sample_block(skin, topology, params, layout, b, run, scaffold, neighbours, progress);
    } catch (const ScaffoldConflict&) {
      BlockSamples out = sample_block(skin, topology, params, layout, b, run, nullptr, neighbours, progress);
      out.stats.scaffold_dropped = true;
      return out;
    }
  };
  if (repair) {
    BlockSamples out = sample({&layout.wide, false, true});
    ++out.stats.repaired_blocks;
    return out;
  }
  try {
    return sample({&layout.narrow, true, false});
  } catch (const BlockOverflow&) {
    BlockSamples out = sample({&layout.wide, true, true});
    ++out.stats.wide_blocks;
    return out;
  }
}

// (sorted key, flipped) of the triangle a b c oriented as given.
std::pair<TriKey, bool> oriented_key(int a, int b, int c) {
  while (a > b || a > c) {  // rotate the smallest first: the same orientation
    const int t = a;
    a = b;
    b = c;
    c = t;
  }
  return b < c ? std::make_pair(TriKey{a, b, c}, false) : std::make_pair(TriKey{a, c, b}, true);
}

// Phase 3 for one slab: the restricted Delaunay triangles whose lowest-numbered vertex lies in
// it, in global sample numbers (first[k] is block k's first sample).
std::vector<std::pair<TriKey, bool>> block_triangles(const SkinModel& skin, const RubParameters& params,
                                                     const BlockLayout& layout, std::size_t b,
                                                     const std::vector<BlockSamples>& blocks,
                                                     const std::vector<std::size_t>& first, std::size_t& cells) {
  const Slab& slab = layout.slabs[b];
  const Window own{layout.axis, slab.lo, slab.hi};
  const Window seen{layout.axis, slab.lo - layout.triangle_halo, slab.hi + layout.triangle_halo};
  State st(skin, params);
  start_triangulation(st, nullptr);
  std::vector<int> global;  // local sample id -> global
  std::vector<std::pair<Point, int>> points;
  const std::size_t k0 = b >= 2 ? b - 2 : 0, k1 = std::min(blocks.size(), b + 3);
  for (std::size_t k = k0; k < k1; ++k) {
    const BlockSamples& bl = blocks[k];
    for (std::size_t i = 0; i < bl.pos.size(); ++i) {
      if (!seen.contains(bl.pos[i])) continue;
      Samples& s = st.samples;
      const int id = static_cast<int>(s.pos.size());
      s.pos.push_back(bl.pos[i]);
      s.normal.push_back(bl.normal[i]);
      s.rho.push_back(bl.rho[i]);
      s.cell.push_back(bl.cell[i]);
      s.shell.push_back(bl.shell[i]);
      global.push_back(static_cast<int>(first[k] + i));
      points.emplace_back(point(bl.pos[i]), id);
    }
  }
  st.dt.insert(points.begin(), points.end());  // spatially sorted by CGAL; info = local id
  points = {};
  cells = st.dt.number_of_cells();
  std::vector<std::pair<TriKey, bool>> out;
  // Owner of a triangle: the slab of its lowest-numbered vertex (all slabs see the same positions).
  const auto owned = [&](int a, int bb, int c) {
    const int low = std::min({global[a], global[bb], global[c]});
    const int local = low == global[a] ? a : low == global[bb] ? bb : c;
    return own.contains(st.samples.pos[local]);
  };
  for (const auto& [key, flipped] : restricted_delaunay_triangles(st, nullptr, owned)) {
    const int a = global[key[0]], bb = global[key[1]], c = global[key[2]];
    out.push_back(flipped ? oriented_key(a, c, bb) : oriented_key(a, bb, c));
  }
  return out;
}

// Runs body(i) for i in [0, n) on the arena's threads, one block per task.
template <class Body>
void for_each_block(tbb::task_arena& arena, std::size_t n, const Body& body) {
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i) body(i);
                      },
                      tbb::simple_partitioner());
  });
}

void add_stats(RubStats& total, const RubStats& s) {
  total.insertions += s.insertions;
  total.rejected_points += s.rejected_points;
  total.front_edges_processed += s.front_edges_processed;
  total.seeds += s.seeds;
  total.scaffold_dropped = total.scaffold_dropped || s.scaffold_dropped;
  total.seconds_delaunay += s.seconds_delaunay;
  total.halo_insertions += s.halo_insertions;
  total.wide_blocks += s.wide_blocks;
  total.repaired_blocks += s.repaired_blocks;
}

// Skin that a block found left unsampled beyond its wide reach lies in a neighbouring slab whose
// own seeds never reached it (a piece of skin cut off by the slab's edges). That slab is run
// again with its own and its neighbours' samples, which give the open front there, and no
// seeds; its new samples are appended to its own. The slabs run again in one pass share a
// parity (every one flagged by a block of the other), so none is next to another; a repair that
// overflows in turn flags its own neighbours for the next pass. Still open after kRepairPasses:
// BlockOverflow.
constexpr int kRepairPasses = 8;

template <class Arena>
void repair_blocks(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                   const BlockLayout& layout, const ScaffoldPoints* scaffold, Arena& arena,
                   std::vector<BlockSamples>& blocks, BlockProgress& progress) {
  const std::size_t n = blocks.size();
  std::vector<int> sides(n);
  for (std::size_t b = 0; b < n; ++b) sides[b] = blocks[b].overflow_sides;
  for (int pass = 0;; ++pass) {
    std::vector<std::size_t> targets;
    for (std::size_t b = 0; b < n; ++b) {
      if ((sides[b] & 1) && b > 0) targets.push_back(b - 1);
      if ((sides[b] & 2) && b + 1 < n) targets.push_back(b + 1);
    }
    std::sort(targets.begin(), targets.end());
    targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
    if (targets.empty()) return;
    if (pass == kRepairPasses) throw BlockOverflow{};
    std::fill(sides.begin(), sides.end(), 0);
    std::vector<BlockSamples> added(targets.size());
    for_each_block(arena, targets.size(), [&](std::size_t i) {
      const std::size_t b = targets[i];
      std::vector<const BlockSamples*> seen;
      if (b > 0) seen.push_back(&blocks[b - 1]);
      seen.push_back(&blocks[b]);
      if (b + 1 < n) seen.push_back(&blocks[b + 1]);
      added[i] = sample_block_safely(skin, topology, params, layout, b, scaffold, seen, progress, true);
    });
    for (std::size_t i = 0; i < targets.size(); ++i) {
      BlockSamples& bl = blocks[targets[i]];
      const BlockSamples& a = added[i];
      bl.pos.insert(bl.pos.end(), a.pos.begin(), a.pos.end());
      bl.normal.insert(bl.normal.end(), a.normal.begin(), a.normal.end());
      bl.rho.insert(bl.rho.end(), a.rho.begin(), a.rho.end());
      bl.cell.insert(bl.cell.end(), a.cell.begin(), a.cell.end());
      bl.shell.insert(bl.shell.end(), a.shell.begin(), a.shell.end());
      add_stats(bl.stats, a.stats);
      bl.cells = std::max(bl.cells, a.cells);
      sides[targets[i]] = a.overflow_sides;
    }
  }
}

}  // namespace

namespace {

BlockLayout empty_layout(const SkinModel& skin) {
  BlockLayout layout;
  const auto box = skin.bounding_box();
  const Vec3 extent = box[1] - box[0];
  extent.maxCoeff(&layout.axis);
  double rho_max = 0, ball_max = 0;
  for (std::size_t i = 0; i < skin.num_balls(); ++i) {
    rho_max = std::max(rho_max, patch_radius(skin, i));
    ball_max = std::max(ball_max, skin.ball_radius(i));
  }
  // A slab's front stops within a sample spacing of its edge, but a piece of skin with no probe
  // crossing of its own (a small cavity cut by the slab's edge) is left to the neighbours whole:
  // on achbp at probe 0 one reached 1.7 ball radii into its slab. A placement beyond reach, short
  // of where the halo's cut makes front edges of its own, raises BlockOverflow. Decisions see
  // 0.57 rho: triangle_halo covers them.
  // Narrow first (on the shared molecules at probe 1.4 no sample went 0.2 A past its slab).
  const auto reach = [rho_max](double r) { return BlockLayout::Reach{r, r + 0.5 * rho_max, r + 2.5 * rho_max}; };
  layout.narrow = reach(rho_max);
  layout.wide = reach(2.0 * ball_max);
  layout.triangle_halo = 1.5 * rho_max;
  // Concurrent second-phase blocks b and b + 2 place samples within reach of their slabs and
  // decide within 0.57 rho of them: the slab between keeps them apart.
  layout.min_width = 2.0 * layout.wide.reach + rho_max;
  return layout;
}

}  // namespace

BlockLayout choose_blocks(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params) {
  if (params.block_width < 0 || params.retain_triangulation) return {};  // a volume needs one triangulation
  BlockLayout layout = empty_layout(skin);
  const double min_width = layout.min_width;
  const auto box = skin.bounding_box();
  std::vector<double> cuts;  // interior slab boundaries, ascending
  if (params.block_width > 0) {
    if (params.block_width < min_width)
      throw std::invalid_argument("block width " + std::to_string(params.block_width) + " A is below the " +
                                  std::to_string(min_width) +
                                  " A this skin needs (twice how far a slab's second-phase block may place samples past it, "
                                  "plus the skin's largest local length scale)");
    for (double x = box[0][layout.axis] + params.block_width; x < box[1][layout.axis]; x += params.block_width)
      cuts.push_back(x);
  } else {
    const double estimate = estimate_samples(skin, params.gamma);
    if (!meshes_in_blocks(skin, params, estimate)) return {};
    // Cuts at quantiles of the probes (which follow the skin's area), none closer than min_width.
    std::vector<double> t;
    t.reserve(topology.probes.size());
    for (const SurfaceProbe& p : topology.probes) t.push_back(skin.ball_center(static_cast<std::size_t>(p.ball))[layout.axis]);
    std::sort(t.begin(), t.end());
    const std::size_t n_blocks = static_cast<std::size_t>(std::ceil(estimate / kBlockSamples));
    double last = box[0][layout.axis];
    for (std::size_t k = 1; k < n_blocks; ++k) {
      const double x = t[k * t.size() / n_blocks];
      if (x - last >= min_width && box[1][layout.axis] - x >= min_width) {
        cuts.push_back(x);
        last = x;
      }
    }
  }
  if (cuts.empty()) return layout;
  double lo = -HUGE_VAL;
  for (double x : cuts) {
    layout.slabs.push_back({lo, x});
    lo = x;
  }
  layout.slabs.push_back({lo, HUGE_VAL});
  return layout;
}

MeshedSamples mesh_in_blocks(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                             const BlockLayout& layout, RubStats& stats) {
  const std::size_t n = layout.slabs.size();
  tbb::task_arena arena(params.threads > 0 ? params.threads : tbb::task_arena::automatic);
  const auto t0 = Clock::now();
  std::optional<ScaffoldPoints> scaffold;
  if (params.scaffold) scaffold = scaffold_points(skin);
  const ScaffoldPoints* sc = scaffold ? &*scaffold : nullptr;
  std::vector<BlockSamples> blocks(n);
  BlockProgress progress(params, n);
  for (std::size_t phase = 0; phase < 2; ++phase) {
    const std::size_t count = (n - phase + 1) / 2;  // slabs phase, phase + 2, ...
    for_each_block(arena, count, [&](std::size_t i) {
      const std::size_t b = phase + 2 * i;
      std::vector<const BlockSamples*> neighbours;
      if (phase == 1) {
        neighbours.push_back(&blocks[b - 1]);
        if (b + 1 < n) neighbours.push_back(&blocks[b + 1]);
      }
      blocks[b] = sample_block_safely(skin, topology, params, layout, b, sc, neighbours, progress);
      progress.block_done();
    });
  }
  repair_blocks(skin, topology, params, layout, sc, arena, blocks, progress);
  stats.scaffold_points = sc ? sc->points.size() : 0;
  scaffold.reset();
  stats.seconds_meshing = seconds_since(t0);

  const auto t1 = Clock::now();
  std::vector<std::size_t> first(n + 1, 0);
  for (std::size_t b = 0; b < n; ++b) first[b + 1] = first[b] + blocks[b].pos.size();
  std::vector<std::vector<std::pair<TriKey, bool>>> triangles(n);
  std::vector<std::size_t> cells(n, 0);
  for_each_block(arena, n, [&](std::size_t b) { triangles[b] = block_triangles(skin, params, layout, b, blocks, first, cells[b]); });

  MeshedSamples out;
  stats.blocks = n;
  for (std::size_t b = 0; b < n; ++b) {
    add_stats(stats, blocks[b].stats);
    stats.peak_block_cells = std::max({stats.peak_block_cells, blocks[b].cells, cells[b]});
  }
  out.pos.reserve(first[n]);
  out.normal.reserve(first[n]);
  out.rho.reserve(first[n]);
  out.shell.reserve(first[n]);
  for (BlockSamples& bl : blocks) {
    out.pos.insert(out.pos.end(), bl.pos.begin(), bl.pos.end());
    out.normal.insert(out.normal.end(), bl.normal.begin(), bl.normal.end());
    out.rho.insert(out.rho.end(), bl.rho.begin(), bl.rho.end());
    out.shell.insert(out.shell.end(), bl.shell.begin(), bl.shell.end());
    bl = BlockSamples();
  }
  std::size_t total = 0;
  for (const auto& t : triangles) total += t.size();
  out.restricted.reserve(total);
  for (auto& t : triangles) {
    out.restricted.insert(out.restricted.end(), t.begin(), t.end());
    t = {};
  }
  std::sort(out.restricted.begin(), out.restricted.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  // Each triangle has one owner, so a repeat would be a seam computed twice: say so.
  const auto dup = std::adjacent_find(out.restricted.begin(), out.restricted.end(),
                                      [](const auto& x, const auto& y) { return x.first == y.first; });
  if (dup != out.restricted.end()) throw std::logic_error("RUB mesher: a triangle computed by two blocks");
  stats.seconds_cleanup = seconds_since(t1);
  return out;
}

}  // namespace skinmesh::surface::rub

namespace skinmesh::surface {

double min_block_width(const SkinModel& skin) { return rub::empty_layout(skin).min_width; }

bool meshes_in_blocks(const SkinModel& skin, const RubParameters& params, double estimated_samples) {
  if (params.block_width < 0 || params.retain_triangulation) return false;
  if (params.block_width > 0) return true;
  const auto box = skin.bounding_box();
  return estimated_samples >= kBlockedFromSamples && (box[1] - box[0]).maxCoeff() >= 2.0 * min_block_width(skin);
}

}  // namespace skinmesh::surface
