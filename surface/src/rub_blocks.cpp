// Meshing in blocks: the skin is cut by a grid (along its one to three longest axes) and each
// block is sampled in its own Delaunay triangulation, so that blocks can be meshed concurrently
// and only the triangulations of the blocks being meshed are held at a time.
//
// Sampling, colour by colour (the parity of a block's grid coordinates: two blocks of one colour
// are never neighbours, so those of a colour run concurrently). A block of colour 0 seeds the
// shells where its probes meet the skin (shell_points) and advances the front inside its box
// only. A block of a later colour first inserts the samples of its finished neighbours within
// `halo` of it (recomputing their candidate triangles, whose front edges are where those
// stopped), then advances that front and its own seeds, placing samples up to `reach` beyond
// its box: that closes the seams and whatever the neighbours left near their edges (narrow reach
// first, the wide one when a placement falls beyond it in a finished block); what it leaves at
// the faces of unfinished neighbours is theirs to close. With one axis cut these are the two
// phases of slabs, even then odd. A triangle belongs to one block (BlockLayout::triangle_owner),
// the last to run of those that may place a sample deciding it: at the end of its sampling that
// block's own triangulation holds every such sample, and it takes its restricted Delaunay
// triangles from there, with no second triangulation. Where a block took the wide reach or was
// repaired, samples may have come after its neighbours took theirs: the triangles within reach
// of it are computed again at the end, in a triangulation of the final samples there.
//
// Every decision about a place depends only on the samples within 0.57 rho of it (the radius
// bound of rub_scaffold.cpp; the gamma-ball test reaches less far), and halo - reach exceeds
// the largest rho: each block decides as one triangulation of all samples would. A block is at
// least min_width = 2 wide reach + rho wide, so samples of blocks that are not neighbours are
// more than reach + rho apart and never meet in a decision. Each block's result is a function
// of the grid alone, so the mesh is the same for any thread count.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <CGAL/spatial_sort.h>
#include <CGAL/Spatial_sort_traits_adapter_3.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_for_each.h>
#include <tbb/task_arena.h>

#include "rub_blocks.hpp"

namespace skinmesh::surface::rub {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Blocks of about this many samples (estimate_samples) each, where the skin is wide enough.
constexpr double kBlockSamples = 200000;

// SampleRef: the neighbour's slot above these bits, the index below.
constexpr int kRefIndexBits = 27;

SampleRef sample_ref(const BlockLayout& layout, std::size_t b, std::size_t from, std::size_t index) {
  if (index >> kRefIndexBits) throw std::length_error("RUB mesher: a block of more than 2^27 samples");
  const auto c = layout.coords(b), f = layout.coords(from);
  const int slot = (f[0] - c[0] + 1) + 3 * (f[1] - c[1] + 1) + 9 * (f[2] - c[2] + 1);
  return (static_cast<SampleRef>(slot) << kRefIndexBits) | static_cast<SampleRef>(index);
}
// The grid coordinates of the block a reference of block b's points to (outside the grid for a
// damaged reference).
std::array<int, 3> ref_coords(const BlockLayout& layout, std::size_t b, SampleRef r) {
  const int slot = static_cast<int>(r >> kRefIndexBits);
  auto c = layout.coords(b);
  c[0] += slot % 3 - 1;
  c[1] += slot / 3 % 3 - 1;
  c[2] += slot / 9 - 1;
  return c;
}
std::size_t ref_block(const BlockLayout& layout, std::size_t b, SampleRef r) { return layout.index(ref_coords(layout, b, r)); }
std::size_t ref_index(SampleRef r) { return r & ((SampleRef(1) << kRefIndexBits) - 1); }

// The lexicographically least of a triangle's corners: the point its owner is chosen by, the
// same in every triangulation that holds the triangle.
const Vec3& least_corner(const Vec3& a, const Vec3& b, const Vec3& c) {
  const auto less = [](const Vec3& x, const Vec3& y) {
    return std::lexicographical_compare(x.data(), x.data() + 3, y.data(), y.data() + 3);
  };
  const Vec3& ab = less(b, a) ? b : a;
  return less(c, ab) ? c : ab;
}

// The restricted Delaunay triangles of st's samples that block b owns and whose least corner
// `where` accepts, oriented out of the body, each corner as id_of(local sample id).
template <class Id, class IdOf, class Where>
std::vector<std::array<Id, 3>> owned_triangles(const State& st, const BlockLayout& layout, std::size_t b,
                                               const IdOf& id_of, const Where& where) {
  const std::vector<Vec3>& pos = st.samples.pos;
  const auto owned = [&](int x, int y, int z) {
    const Vec3& p = least_corner(pos[x], pos[y], pos[z]);
    return where(p) && layout.triangle_owner(p) == b;
  };
  std::vector<std::array<Id, 3>> out;
  for (const auto& [key, flipped] : restricted_delaunay_triangles(st, nullptr, owned)) {
    const Id x = id_of(key[0]), y = id_of(key[1]), z = id_of(key[2]);
    out.push_back(flipped ? std::array<Id, 3>{x, z, y} : std::array<Id, 3>{x, y, z});
  }
  return out;
}

// Neighbour samples in spatial order, with where they came from.
struct HaloSample {
  Point p;
  std::size_t block;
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
  // done of blocks are finished, with samples samples among them.
  BlockProgress(const RubParameters& params, std::size_t blocks, std::size_t done = 0, std::size_t samples = 0)
      : params_(params), blocks_(blocks), samples_(samples), done_(done) {}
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
  std::atomic<std::size_t> samples_, done_;
  std::mutex mutex_;
};

// How a block run treats its block: the first sampling (seeded, narrow reach, widening at an
// alarm, the owned triangles taken at the end) or a repair (wide reach, no seeds, alarms
// recorded, no triangles).
struct BlockRun {
  const BlockLayout::Reach* far;
  bool seeds = true;
  bool record_overflow = false;
};

// Samples one block: the samples of the finished blocks `neighbours` first (in a repair the
// block's own are among them), then the front they leave, then the block's own seeds. done[k]:
// block k is finished (skin beyond reach there is an alarm). Returns the new samples only, and
// after a first sampling the triangles the block owns. Throws ScaffoldConflict as the serial
// mesher does.
BlockSamples sample_block(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                          const BlockLayout& layout, std::size_t b, const BlockRun& run,
                          const ScaffoldPoints* scaffold, const std::vector<BlockSamples>& blocks,
                          const std::vector<std::size_t>& neighbours, const std::vector<char>& done,
                          BlockProgress& progress) {
  const Box own = layout.box(b);
  const bool extends = !neighbours.empty();
  const BlockLayout::Reach* far = run.far;
  Window window;
  const auto set_reach = [&] {
    window.box = own.grown(extends ? far->reach : 0.0);
    // Beyond reach and short of the halo's last stretch (where its cut leaves front edges of
    // its own), a placement in a finished block means it left skin unsampled deeper than reach.
    if (extends) {
      window.alarm = own.grown(far->alarm);
      window.sampled = [&](const Vec3& x) { return done[layout.block_of(x)] != 0; };
    }
  };
  set_reach();
  Box seen = own.grown(far->halo);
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

  // Where each local sample comes from: a neighbour's (inserted here) or the block's own.
  constexpr SampleRef kOwn = ~SampleRef(0);
  std::vector<SampleRef> ref;
  // The neighbours' samples in `outer` but not in `inner`, spatially sorted.
  const auto insert_halo = [&](const Box& inner, const Box& outer) {
    ref.resize(st.samples.pos.size(), kOwn);
    std::vector<HaloSample> halo;
    for (const std::size_t k : neighbours) {
      const BlockSamples& nb = blocks[k];
      for (std::size_t i = 0; i < nb.pos.size(); ++i)
        if (outer.contains(nb.pos[i]) && !inner.contains(nb.pos[i])) halo.push_back({point(nb.pos[i]), k, static_cast<int>(i)});
    }
    CGAL::spatial_sort(halo.begin(), halo.end(), CGAL::Spatial_sort_traits_adapter_3<K, HaloPointMap>());
    // Into a triangulation of no samples yet the halo goes in alone, and its candidates are
    // found once at the end instead of star by star (most stars' facets would not last).
    const bool batch = st.samples.pos.empty();
    DT::Cell_handle hint;
    for (const HaloSample& h : halo) {
      const BlockSamples& nb = blocks[h.block];
      st.current_shell = nb.shell[h.index];
      const DT::Vertex_handle v = batch ? insert_sample_alone(st, nb.pos[h.index], nb.cell[h.index], hint)
                                        : insert_sample(st, nb.pos[h.index], nb.cell[h.index], hint);
      if (v == DT::Vertex_handle()) continue;
      hint = v->cell();
      ref.push_back(sample_ref(layout, b, h.block, static_cast<std::size_t>(h.index)));
      ++st.stats.halo_insertions;
    }
    if (batch) extract_all_candidate_triangles(st);
    reported = st.samples.pos.size();  // the neighbours counted them
  };
  insert_halo(Box::empty(), seen);
  // A placement beyond the narrow reach, in a finished block, from an edge of the block's own:
  // the front goes on with the wide reach, with the neighbours' samples the wider halo adds.
  const auto advance = [&] {
    while (!advance_front(st, bound, window, report)) {
      const Box narrow_seen = seen;
      far = &layout.wide;
      set_reach();
      seen = own.grown(far->halo);
      insert_halo(narrow_seen, seen);
      st.record_overflow = true;
      ++st.stats.wide_blocks;
    }
  };
  advance();

  // Seeds: each shell's own seed when it lies here, then the probes' crossings; those in the
  // wide window beyond the narrow one only once the block has widened.
  std::vector<ShellPoint> seeds;
  const Box widest = own.grown(extends ? layout.wide.reach : 0.0);
  for (std::size_t i = 0; i < topology.shells.size() && run.seeds; ++i) {
    const Shell& shell = topology.shells[i];
    if (shell.seed_cell >= 0 && widest.contains(shell.seed))
      seeds.push_back({shell.seed, skin.locate(shell.seed, shell.seed_cell), static_cast<int>(i)});
  }
  const Box probed = widest.grown(layout.wide.halo);  // probes whose crossing may lie in the window
  if (run.seeds)
    for (const ShellPoint& sp : shell_points(skin, topology, probed.lo, probed.hi))
      if (widest.contains(sp.point)) seeds.push_back(sp);
  // The second pass takes the seeds the first left outside a window that widened after them
  // (a block widens at most once).
  std::vector<char> seeded(seeds.size(), 0);
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      if (seeded[i] || !window.contains(seeds[i].point)) continue;
      seeded[i] = 1;
      st.current_shell = seeds[i].shell;
      if (seed_triangle(st, seeds[i].point, seeds[i].cell)) ++st.stats.seeds;
      advance();
    }
  report();
  ref.resize(st.samples.pos.size(), kOwn);
  BlockSamples out;
  Samples& s = st.samples;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    if (ref[i] != kOwn) continue;
    ref[i] = sample_ref(layout, b, b, out.pos.size());
    out.pos.push_back(s.pos[i]);
    out.cell.push_back(s.cell[i]);
    out.shell.push_back(s.shell[i]);
  }
  if (run.seeds)
    out.triangles = owned_triangles<SampleRef>(
        st, layout, b, [&](int i) { return ref[static_cast<std::size_t>(i)]; }, [](const Vec3&) { return true; });
  st.stats.scaffold_points = st.scaffold.pos.size();
  out.stats = st.stats;
  out.cells = st.dt.number_of_cells();
  out.overflow_points = std::move(st.overflow_points);
  return out;
}

// sample_block with the scaffold, or without it when a sample came too close to a scaffold
// point (as the serial mesher falls back). A first sampling takes the narrow reach (and widens
// where it must); a repair (repair = true) takes the wide one at once.
BlockSamples sample_block_safely(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                                 const BlockLayout& layout, std::size_t b, const ScaffoldPoints* scaffold,
                                 const std::vector<BlockSamples>& blocks, const std::vector<std::size_t>& neighbours,
                                 const std::vector<char>& done, BlockProgress& progress, bool repair = false) {
  const auto sample = [&](const BlockRun& run) {
    try {
      return sample_block(skin, topology, params, layout, b, run, scaffold, blocks, neighbours, done, progress);
    } catch (const ScaffoldConflict&) {
      BlockSamples out =
          sample_block(skin, topology, params, layout, b, run, nullptr, blocks, neighbours, done, progress);
      out.stats.scaffold_dropped = true;
      return out;
    }
  };
  if (!repair) return sample({&layout.narrow, true, false});
  BlockSamples out = sample({&layout.wide, false, true});
  ++out.stats.repaired_blocks;
  return out;
}

// The triangle a b c rotated to put its smallest vertex first: the same orientation.
std::array<int, 3> smallest_first(int a, int b, int c) {
  while (a > b || a > c) {
    const int t = a;
    a = b;
    b = c;
    c = t;
  }
  return {a, b, c};
}

// The block and its neighbours, ascending: every block whose samples may lie near it.
std::vector<std::size_t> block_and_neighbours(const BlockLayout& layout, std::size_t b) {
  std::vector<std::size_t> ids = layout.neighbours(b);
  ids.insert(std::upper_bound(ids.begin(), ids.end(), b), b);
  return ids;
}

// Where samples may have come after a block took its triangles, for each block: the boxes,
// grown by the wide reach and triangle_halo, of the later samplings that may reach what it owns
// (a block's when it took the wide reach, for its lower-colour neighbours, which it may reach
// beyond their owner margin; a repaired block's, for it and all its neighbours). A triangle
// whose least corner lies in none keeps what its owner found.
std::vector<std::vector<Box>> stale_regions(const BlockLayout& layout, const std::vector<BlockSamples>& blocks) {
  std::vector<std::vector<Box>> out(blocks.size());
  for (std::size_t j = 0; j < blocks.size(); ++j) {
    const bool wide = blocks[j].stats.wide_blocks > 0, repaired = blocks[j].stats.repaired_blocks > 0;
    if (!wide && !repaired) continue;
    const Box reached = layout.box(j).grown(layout.wide.reach + layout.triangle_halo);
    if (repaired) out[j].push_back(reached);
    for (const std::size_t k : layout.neighbours(j))
      if (repaired || layout.color(k) < layout.color(j)) out[k].push_back(reached);
  }
  return out;
}

bool in_any(const std::vector<Box>& boxes, const Vec3& x) {
  return std::any_of(boxes.begin(), boxes.end(), [&](const Box& b) { return b.contains(x); });
}

// Block b's owned triangles with least corner in `stale`, computed again from the final
// samples, oriented, in global sample numbers (first[k] is block k's first sample): in a triangulation
// of the samples within triangle_halo of those and of the block's owner margin. They lie in it
// and its neighbours (samples of other blocks are more than min_width - wide reach away).
std::vector<std::array<int, 3>> block_triangles(const SkinModel& skin, const RubParameters& params,
                                                const BlockLayout& layout, std::size_t b, const std::vector<Box>& stale,
                                                const std::vector<BlockSamples>& blocks,
                                                const std::vector<std::size_t>& first, std::size_t& cells) {
  const Box seen = layout.box(b).grown(layout.owner_margin + layout.triangle_halo);
  std::vector<Box> near_stale;
  for (const Box& box : stale) near_stale.push_back(box.grown(layout.triangle_halo));
  State st(skin, params);
  start_triangulation(st, nullptr);
  std::vector<int> global;  // local sample id -> global
  std::vector<std::pair<Point, int>> points;
  for (const std::size_t k : block_and_neighbours(layout, b)) {
    const BlockSamples& bl = blocks[k];
    for (std::size_t i = 0; i < bl.pos.size(); ++i) {
      if (!seen.contains(bl.pos[i]) || !in_any(near_stale, bl.pos[i])) continue;
      Samples& s = st.samples;
      const int id = static_cast<int>(s.pos.size());
      s.pos.push_back(bl.pos[i]);
      s.normal.push_back(skin.normal(bl.pos[i], bl.cell[i]));
      s.rho.push_back(skin.local_length_scale(bl.pos[i], bl.cell[i]));
      s.cell.push_back(bl.cell[i]);
      s.shell.push_back(bl.shell[i]);
      global.push_back(static_cast<int>(first[k] + i));
      points.emplace_back(point(bl.pos[i]), id);
    }
  }
  st.dt.insert(points.begin(), points.end());  // spatially sorted by CGAL; info = local id
  points = {};
  cells = st.dt.number_of_cells();
  return owned_triangles<int>(
      st, layout, b, [&](int i) { return global[static_cast<std::size_t>(i)]; },
      [&](const Vec3& p) { return in_any(stale, p); });
}

// Hands the pages of freed blocks back to the system. The blocks' arrays lie in malloc's heap,
// which keeps freed chunks: without this, the mesh's arrays, allocated afresh while the blocks
// are copied into them, would add to the blocks' pages instead of replacing them (1.7 GB of
// the peak on 1ihm).
void return_freed_memory() {
#ifdef __GLIBC__
  malloc_trim(0);
#endif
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

// Skin that a block found left unsampled beyond its wide reach lies in a finished block whose
// own seeds never reached it (a piece of skin cut off by the block's faces). That block is run
// again with its own and its neighbours' samples, which give the open front there, and no
// seeds; its new samples are appended to its own. A pass runs the blocks to repair colour by
// colour, so that none runs beside a neighbour; a repair that finds skin unsampled in turn
// flags those blocks for the next pass. Still open after kRepairPasses: BlockOverflow.
constexpr int kRepairPasses = 8;

template <class Arena>
void repair_blocks(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                   const BlockLayout& layout, const ScaffoldPoints* scaffold, Arena& arena,
                   std::vector<BlockSamples>& blocks, BlockProgress& progress) {
  const std::size_t n = blocks.size();
  const std::vector<char> done(n, 1);
  std::vector<Vec3> pending;
  for (BlockSamples& bl : blocks) {
    pending.insert(pending.end(), bl.overflow_points.begin(), bl.overflow_points.end());
    bl.overflow_points = {};
  }
  for (int pass = 0;; ++pass) {
    std::vector<std::size_t> targets;
    for (const Vec3& p : pending) targets.push_back(layout.block_of(p));
    std::sort(targets.begin(), targets.end());
    targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
    if (targets.empty()) return;
    if (pass == kRepairPasses) throw BlockOverflow{};
    pending.clear();
    for (int color = 0; color < 8; ++color) {
      std::vector<std::size_t> ids;
      for (std::size_t b : targets)
        if (layout.color(b) == color) ids.push_back(b);
      std::vector<BlockSamples> added(ids.size());
      for_each_block(arena, ids.size(), [&](std::size_t i) {
        added[i] = sample_block_safely(skin, topology, params, layout, ids[i], scaffold, blocks,
                                       block_and_neighbours(layout, ids[i]), done, progress, true);
      });
      for (std::size_t i = 0; i < ids.size(); ++i) {
        BlockSamples& bl = blocks[ids[i]];
        const BlockSamples& a = added[i];
        bl.pos.insert(bl.pos.end(), a.pos.begin(), a.pos.end());
        bl.cell.insert(bl.cell.end(), a.cell.begin(), a.cell.end());
        bl.shell.insert(bl.shell.end(), a.shell.begin(), a.shell.end());
        add_stats(bl.stats, a.stats);
        bl.cells = std::max(bl.cells, a.cells);
        pending.insert(pending.end(), a.overflow_points.begin(), a.overflow_points.end());
      }
    }
  }
}

}  // namespace

namespace {

BlockLayout empty_layout(const SkinModel& skin) {
  BlockLayout layout;
  double rho_max = 0, ball_max = 0;
  for (std::size_t i = 0; i < skin.num_balls(); ++i) {
    rho_max = std::max(rho_max, patch_radius(skin, i));
    ball_max = std::max(ball_max, skin.ball_radius(i));
  }
  // A block's front stops within a sample spacing of its faces, but a piece of skin with no
  // probe crossing of its own (a small cavity cut by a face) is left to the neighbours whole:
  // on achbp at probe 0 one reached 1.7 ball radii into its slab. A placement beyond reach in a
  // finished block, short of where the halo's cut makes front edges of its own, is an alarm: the
  // block widens. Decisions see 0.57 rho, and the halo's cut spoils the triangulation up to
  // 0.57 rho inside it: 2 rho of halo past the reach keep the two apart with a margin (at 1.6
  // rho, blocks of 2lzt at their narrowest began to take the wide reach).
  // Narrow first (on the shared molecules at probe 1.4 no sample went 0.2 A past its slab).
  const auto reach = [rho_max](double r) { return BlockLayout::Reach{r, r + 0.5 * rho_max, r + 2.0 * rho_max}; };
  layout.narrow = reach(rho_max);
  layout.wide = reach(2.0 * ball_max);
  // Decisions see 0.57 rho of a corner (with a margin). A block sees its finished neighbours'
  // samples up to its halo, beyond the owner margin plus triangle_halo: all that decide its
  // triangles.
  layout.triangle_halo = 0.75 * rho_max;
  layout.owner_margin = layout.narrow.reach + layout.triangle_halo;
  // Concurrent blocks of one colour place samples within reach of their boxes and decide within
  // 0.57 rho of them: the block between keeps them apart. Samples of a block that is not a
  // neighbour (up to the wide reach past it) stay clear of what decides a block's triangles.
  layout.min_width = std::max(2.0 * layout.wide.reach + rho_max,
                              layout.wide.reach + layout.owner_margin + layout.triangle_halo + 0.5 * rho_max);
  return layout;
}

// The axes to cut, longest extent first (ties by axis).
std::vector<int> cut_axes(const Vec3& extent, int count) {
  std::vector<int> axes{0, 1, 2};
  std::stable_sort(axes.begin(), axes.end(), [&](int a, int b) { return extent[a] > extent[b]; });
  axes.resize(static_cast<std::size_t>(std::clamp(count, 1, 3)));
  return axes;
}

}  // namespace

std::array<int, 3> BlockLayout::dims() const {
  return {static_cast<int>(cuts[0].size()) + 1, static_cast<int>(cuts[1].size()) + 1, static_cast<int>(cuts[2].size()) + 1};
}

std::size_t BlockLayout::size() const {
  const auto d = dims();
  return static_cast<std::size_t>(d[0]) * static_cast<std::size_t>(d[1]) * static_cast<std::size_t>(d[2]);
}

std::array<int, 3> BlockLayout::coords(std::size_t b) const {
  const auto d = dims();
  const int i = static_cast<int>(b % static_cast<std::size_t>(d[0]));
  const std::size_t rest = b / static_cast<std::size_t>(d[0]);
  return {i, static_cast<int>(rest % static_cast<std::size_t>(d[1])), static_cast<int>(rest / static_cast<std::size_t>(d[1]))};
}

Box BlockLayout::box(std::size_t b) const {
  const auto c = coords(b);
  Box out;
  for (int a = 0; a < 3; ++a) {
    const std::size_t i = static_cast<std::size_t>(c[a]);
    if (i > 0) out.lo[a] = cuts[a][i - 1];
    if (i < cuts[a].size()) out.hi[a] = cuts[a][i];
  }
  return out;
}

std::size_t BlockLayout::index(const std::array<int, 3>& c) const {
  const auto d = dims();
  return static_cast<std::size_t>(c[0]) +
         static_cast<std::size_t>(d[0]) * (static_cast<std::size_t>(c[1]) + static_cast<std::size_t>(d[1]) * static_cast<std::size_t>(c[2]));
}

int BlockLayout::coordinate(int axis, double x) const {
  const std::vector<double>& cut = cuts[static_cast<std::size_t>(axis)];
  return static_cast<int>(std::upper_bound(cut.begin(), cut.end(), x) - cut.begin());
}

std::size_t BlockLayout::block_of(const Vec3& x) const {
  return index({coordinate(0, x[0]), coordinate(1, x[1]), coordinate(2, x[2])});
}

std::size_t BlockLayout::triangle_owner(const Vec3& p) const {
  std::array<int, 3> c{};
  for (int a = 0; a < 3; ++a) {
    const std::vector<double>& cut = cuts[a];
    int i = coordinate(a, p[a]);
    // Block i spans [cut[i-1], cut[i]); an even i gives way to an odd neighbour within the margin.
    if (i % 2 == 0) {
      if (i > 0 && p[a] < cut[static_cast<std::size_t>(i - 1)] + owner_margin)
        --i;
      else if (i < static_cast<int>(cut.size()) && p[a] >= cut[static_cast<std::size_t>(i)] - owner_margin)
        ++i;
    }
    c[a] = i;
  }
  return index(c);
}

std::vector<std::size_t> BlockLayout::of_color(int c) const {
  std::vector<std::size_t> out;
  for (std::size_t b = 0; b < size(); ++b)
    if (color(b) == c) out.push_back(b);
  return out;
}

int BlockLayout::color(std::size_t b) const {
  const auto c = coords(b);
  return (c[0] & 1) | ((c[1] & 1) << 1) | ((c[2] & 1) << 2);
}

std::vector<std::size_t> BlockLayout::neighbours(std::size_t b) const {
  const auto d = dims();
  const auto c = coords(b);
  std::vector<std::size_t> out;
  for (int k = std::max(0, c[2] - 1); k <= std::min(d[2] - 1, c[2] + 1); ++k)
    for (int j = std::max(0, c[1] - 1); j <= std::min(d[1] - 1, c[1] + 1); ++j)
      for (int i = std::max(0, c[0] - 1); i <= std::min(d[0] - 1, c[0] + 1); ++i) {
        const std::size_t id = index({i, j, k});
        if (id != b) out.push_back(id);
      }
  return out;
}

BlockLayout choose_blocks(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params) {
  if (params.block_width < 0 || params.retain_triangulation) return {};  // a volume needs one triangulation
  BlockLayout layout = empty_layout(skin);
  const double min_width = layout.min_width;
  const auto box = skin.bounding_box();
  const Vec3 extent = box[1] - box[0];
  const std::vector<int> axes = cut_axes(extent, params.block_axes);
  if (params.block_width > 0) {
    if (params.block_width < min_width)
      throw std::invalid_argument("block width " + std::to_string(params.block_width) + " A is below the " +
                                  std::to_string(min_width) +
                                  " A this skin needs (twice how far a block may place samples past its box, "
                                  "plus the skin's largest local length scale)");
    for (int a : axes)
      for (double x = box[0][a] + params.block_width; x < box[1][a]; x += params.block_width) layout.cuts[a].push_back(x);
    return layout;
  }
  const double estimate = estimate_samples(skin, params);
  if (!meshes_in_blocks(skin, params, estimate)) return layout;
  // Blocks of about kBlockSamples estimated samples: as many along each axis cut as its share
  // of the extent gives, cut at quantiles of the probes (which follow the skin's area) along it,
  // no two cuts closer than min_width.
  const double n_blocks = std::ceil(estimate / kBlockSamples);
  double volume = 1;
  for (int a : axes) volume *= extent[a];
  const double per_length = std::pow(n_blocks / volume, 1.0 / static_cast<double>(axes.size()));
  for (int a : axes) {
    const std::size_t n = static_cast<std::size_t>(std::max(1.0, std::round(extent[a] * per_length)));
    std::vector<double> t;
    t.reserve(topology.probes.size());
    for (const SurfaceProbe& p : topology.probes) t.push_back(skin.ball_center(static_cast<std::size_t>(p.ball))[a]);
    std::sort(t.begin(), t.end());
    double last = box[0][a];
    for (std::size_t k = 1; k < n && !t.empty(); ++k) {
      const double x = t[k * t.size() / n];
      if (x - last >= min_width && box[1][a] - x >= min_width) {
        layout.cuts[a].push_back(x);
        last = x;
      }
    }
  }
  return layout;
}

BlockLayout layout_with_cuts(const SkinModel& skin, const std::array<std::vector<double>, 3>& cuts) {
  BlockLayout layout = empty_layout(skin);
  for (int a = 0; a < 3; ++a) {
    const std::vector<double>& c = cuts[static_cast<std::size_t>(a)];
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!std::isfinite(c[i])) throw std::invalid_argument("block grid: a cut that is not a finite number");
      // (cuts a block width apart differ from it by rounding)
      if (i > 0 && !(c[i] - c[i - 1] >= layout.min_width * (1 - 1e-9)))
        throw std::invalid_argument("block grid: cuts along axis " + std::to_string(a) + " at " + std::to_string(c[i - 1]) +
                                    " and " + std::to_string(c[i]) + " A, closer than the " +
                                    std::to_string(layout.min_width) + " A this skin needs");
    }
  }
  layout.cuts = cuts;
  return layout;
}

std::vector<std::size_t> finished_neighbours(const BlockLayout& layout, std::size_t b) {
  std::vector<std::size_t> out;
  for (const std::size_t k : layout.neighbours(b))
    if (layout.color(k) < layout.color(b)) out.push_back(k);
  return out;
}

std::size_t block_with_bad_triangle(const BlockLayout& layout, const std::vector<BlockSamples>& blocks) {
  const auto d = layout.dims();
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    for (const auto& t : blocks[b].triangles)
      for (const SampleRef r : t) {
        const int slot = static_cast<int>(r >> kRefIndexBits);
        const std::array<int, 3> o = ref_coords(layout, b, r);
        if (slot > 26 || o[0] < 0 || o[1] < 0 || o[2] < 0 || o[0] >= d[0] || o[1] >= d[1] || o[2] >= d[2] ||
            ref_index(r) >= blocks[layout.index(o)].pos.size())
          return b;
      }
  }
  return blocks.size();
}

namespace {

// Block b's first sampling with the progress of a whole run.
BlockSamples first_sampling(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                            const BlockLayout& layout, std::size_t b, const ScaffoldPoints* scaffold,
                            const std::vector<BlockSamples>& blocks, BlockProgress& progress) {
  std::vector<char> done(layout.size(), 0);
  for (std::size_t k = 0; k < layout.size(); ++k) done[k] = layout.color(k) < layout.color(b);
  return sample_block_safely(skin, topology, params, layout, b, scaffold, blocks, finished_neighbours(layout, b),
                             done, progress);
}

}  // namespace

BlockSamples sample_block_first(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                                const BlockLayout& layout, std::size_t b, const ScaffoldPoints* scaffold,
                                const std::vector<BlockSamples>& blocks) {
  BlockProgress progress(params, 1);
  BlockSamples out = first_sampling(skin, topology, params, layout, b, scaffold, blocks, progress);
  progress.block_done();
  progress.report();
  return out;
}

MeshedSamples finish_blocks(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                            const BlockLayout& layout, std::optional<ScaffoldPoints>& scaffold,
                            std::vector<BlockSamples>& blocks, RubStats& stats) {
  const std::size_t n = layout.size();
  tbb::task_arena arena(params.threads > 0 ? params.threads : tbb::task_arena::automatic);
  const auto t0 = Clock::now();
  std::size_t sampled = 0;
  for (const BlockSamples& bl : blocks) sampled += bl.pos.size();
  BlockProgress progress(params, n, n, sampled);  // the repairs add samples to finished blocks
  const ScaffoldPoints* sc = scaffold ? &*scaffold : nullptr;
  repair_blocks(skin, topology, params, layout, sc, arena, blocks, progress);
  stats.scaffold_points = sc ? sc->points.size() : 0;
  scaffold.reset();
  stats.seconds_meshing += seconds_since(t0);

  const auto t1 = Clock::now();
  std::vector<std::size_t> first(n + 1, 0);
  for (std::size_t b = 0; b < n; ++b) first[b + 1] = first[b] + blocks[b].pos.size();
  const std::vector<std::vector<Box>> stale = stale_regions(layout, blocks);
  std::vector<std::size_t> rebuilt;
  for (std::size_t b = 0; b < n; ++b)
    if (!stale[b].empty()) rebuilt.push_back(b);
  std::vector<std::vector<std::array<int, 3>>> recomputed(n);
  std::vector<std::size_t> cells(n, 0);
  for_each_block(arena, rebuilt.size(), [&](std::size_t i) {
    const std::size_t b = rebuilt[i];
    recomputed[b] = block_triangles(skin, params, layout, b, stale[b], blocks, first, cells[b]);
  });

  MeshedSamples out;
  stats.blocks = n;
  stats.rebuilt_blocks = rebuilt.size();
  std::size_t total = 0;
  for (std::size_t b = 0; b < n; ++b) {
    add_stats(stats, blocks[b].stats);
    stats.peak_block_cells = std::max({stats.peak_block_cells, blocks[b].cells, cells[b]});
    total += blocks[b].triangles.size() + recomputed[b].size();
  }
  // In block order, each block's freed as it is copied: one copy of the triangles at a time.
  // Each triangle has one owner; a seam computed twice would fail the mesh checks (an edge of
  // four triangles).
  out.triangles.reserve(total);
  for (std::size_t b = 0; b < n; ++b) {
    const auto position = [&](SampleRef r) -> const Vec3& { return blocks[ref_block(layout, b, r)].pos[ref_index(r)]; };
    const auto global = [&](SampleRef r) { return static_cast<int>(first[ref_block(layout, b, r)] + ref_index(r)); };
    for (const auto& t : blocks[b].triangles)
      if (stale[b].empty() || !in_any(stale[b], least_corner(position(t[0]), position(t[1]), position(t[2]))))
        out.triangles.push_back(smallest_first(global(t[0]), global(t[1]), global(t[2])));
    for (const auto& t : recomputed[b]) out.triangles.push_back(smallest_first(t[0], t[1], t[2]));
    recomputed[b] = {};
    blocks[b].triangles = {};
    return_freed_memory();
  }
  out.pos.reserve(first[n]);
  out.normal.resize(first[n]);
  out.rho.resize(first[n]);
  out.shell.reserve(first[n]);
  for (std::size_t b = 0; b < n; ++b) {
    BlockSamples& bl = blocks[b];
    out.pos.insert(out.pos.end(), bl.pos.begin(), bl.pos.end());
    out.shell.insert(out.shell.end(), bl.shell.begin(), bl.shell.end());
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, bl.pos.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          out.normal[first[b] + i] = skin.normal(bl.pos[i], bl.cell[i]);
          out.rho[first[b] + i] = skin.local_length_scale(bl.pos[i], bl.cell[i]);
        }
      });
    });
    bl = BlockSamples();
    return_freed_memory();
  }
  stats.seconds_cleanup = seconds_since(t1);
  return out;
}


MeshedSamples mesh_in_blocks(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                             const BlockLayout& layout, RubStats& stats) {
  const std::size_t n = layout.size();
  tbb::task_arena arena(params.threads > 0 ? params.threads : tbb::task_arena::automatic);
  const auto t0 = Clock::now();
  std::optional<ScaffoldPoints> scaffold;
  if (params.scaffold) scaffold = scaffold_points(skin);
  const ScaffoldPoints* sc = scaffold ? &*scaffold : nullptr;
  std::vector<BlockSamples> blocks(n);
  BlockProgress progress(params, n);
  // A block starts once its lower-colour neighbours, all it reads, are finished: what it reads
  // and which blocks run beside it (never a neighbour) are those of running colour by colour,
  // without waiting at the end of each colour for its slowest block.
  std::vector<std::atomic<int>> waiting(n);
  std::vector<std::size_t> ready;
  for (std::size_t b = 0; b < n; ++b) {
    waiting[b] = static_cast<int>(finished_neighbours(layout, b).size());
    if (waiting[b] == 0) ready.push_back(b);
  }
  arena.execute([&] {
    tbb::parallel_for_each(ready.begin(), ready.end(), [&](std::size_t b, tbb::feeder<std::size_t>& feeder) {
      blocks[b] = first_sampling(skin, topology, params, layout, b, sc, blocks, progress);
      progress.block_done();
      for (const std::size_t k : layout.neighbours(b))
        if (layout.color(k) > layout.color(b) && --waiting[k] == 0) feeder.add(k);
    });
  });
  stats.seconds_meshing = seconds_since(t0);
  return finish_blocks(skin, topology, params, layout, scaffold, blocks, stats);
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
