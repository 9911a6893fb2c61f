// Internal state of the RUB mesher: the samples P_i, their Delaunay triangulation D_i, the
// candidate surface triangles S_i and the front queue Q, as in the paper's Section 3.2.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <tsl/robin_map.h>

#include "skinmesh/grid/hash_grid.hpp"
#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/topology.hpp"

namespace skinmesh::surface::rub {

using grid::HashGrid;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
// Vertex info: what a vertex of the mesher's triangulation is (the accessors below).
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K>;

// A sample has its index (>= 0) as info; a corner of the bounding cube kFarCorner; scaffold
// point k the info scaffold_info(k) = -2 - k. Only samples lie on the skin.
constexpr int kFarCorner = -1;
inline bool is_sample(int info) { return info >= 0; }
inline bool is_scaffold(int info) { return info <= -2; }
inline int scaffold_info(int k) { return -2 - k; }
inline int scaffold_index(int info) { return -2 - info; }
// Cell info: bit i set when facet i is a candidate triangle (kept in both cells of the facet),
// so the hot path asks the triangulation, not a hash map, whether a facet is a candidate.
struct FacetMarks {
  unsigned char bits = 0;    // CGAL leaves cell info uninitialised; cells are recycled
  bool has_circumcentre = false;  // RubCell's circumcentre cache is valid (kept in this padding: 104-byte cells)
  unsigned int visit = 0;    // last star search or star scan that visited the cell (rub_candidates.cpp)
};
// Cell of D_i: CGAL's Delaunay cell with the facet marks and a circumcentre cache kept inline
// (CGAL's Delaunay_triangulation_cell_base_with_circumcenter_3 allocates each cached point on
// the heap, a malloc and a free for nearly every cell the mesher creates).
template <typename GT, typename Base = CGAL::Delaunay_triangulation_cell_base_3<GT>>
class RubCell : public Base {
 public:
  using Vertex_handle = typename Base::Vertex_handle;
  using Point_3 = typename GT::Point_3;
  template <typename TDS2>
  struct Rebind_TDS {
    using Other = RubCell<GT, typename Base::template Rebind_TDS<TDS2>::Other>;
  };
  using Base::Base;

  FacetMarks& info() { return marks_; }
  const FacetMarks& info() const { return marks_; }
  // A cell whose vertices change forgets its circumcentre.
  void set_vertex(int i, Vertex_handle v) {
    marks_.has_circumcentre = false;
    Base::set_vertex(i, v);
  }
  void set_vertices() {
    marks_.has_circumcentre = false;
    Base::set_vertices();
  }
  void set_vertices(Vertex_handle v0, Vertex_handle v1, Vertex_handle v2, Vertex_handle v3) {
    marks_.has_circumcentre = false;
    Base::set_vertices(v0, v1, v2, v3);
  }
  const Point_3& circumcenter(const GT& gt = GT()) const {
    if (!marks_.has_circumcentre) {
      circumcentre_ = Base::circumcenter(gt);
      marks_.has_circumcentre = true;
    }
    return circumcentre_;
  }

 private:
  mutable FacetMarks marks_;
  mutable Point_3 circumcentre_;
};
using Cb = RubCell<K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;

// D_i: CGAL's Delaunay triangulation with its own insertion step split in two. The mesher must
// see the conflict zone before it is filled (its interior facets are the candidates the
// insertion destroys). The public find_conflicts + insert_in_hole pair shows it, but clears and
// re-marks the zone and always builds the star recursively; these two do what
// Delaunay_triangulation_3::insert does between locate and return (small holes filled from the
// boundary list), which took a quarter less time for the same points in the same order.
using DelaunayBase = CGAL::Delaunay_triangulation_3<K, Tds>;
class RubDelaunay : public DelaunayBase {
  using Base = DelaunayBase;

 public:
  // The cells in conflict with p, grown from c (which must be one), with the zone's boundary and
  // interior facets; the cells stay marked for fill_conflict_zone. Dimension 3 only.
  template <class Facets, class Cells>
  void find_conflict_zone(const Point& p, Cell_handle c, Facets& boundary, Cells& cells, Facets& internal) const {
    const Conflict_tester_3 tester(p, this);
    Base::find_conflicts(c, tester,
                         CGAL::make_triple(std::back_inserter(boundary), std::back_inserter(cells), std::back_inserter(internal)));
  }
  // Replaces the zone just found by the star of p; nothing may change the triangulation between
  // the two calls.
  template <class Facets, class Cells>
  Vertex_handle fill_conflict_zone(const Point& p, const Facets& boundary, const Cells& cells) {
    if (tds().is_small_hole(boundary.size())) return this->_insert_in_small_hole(p, cells, boundary);
    return this->_insert_in_hole(p, cells.begin(), cells.end(), boundary.back().first, boundary.back().second);
  }
};
using DT = RubDelaunay;
using Point = DT::Point;

inline Vec3 vec(const Point& p) { return Vec3(p.x(), p.y(), p.z()); }
// Radius of ball i's sphere patch on the skin, sqrt(s) times the skin ball's radius.
inline double patch_radius(const SkinModel& skin, std::size_t i) {
  return std::sqrt(skin.parameters().shrink) * skin.ball_radius(i);
}
inline Point point(const Vec3& v) { return Point(v.x(), v.y(), v.z()); }

using TriKey = std::array<int, 3>;  // sorted sample ids
using EdgeKey = std::uint64_t;      // (min id << 32) | max id

inline TriKey tri_key(int a, int b, int c) {
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  return {a, b, c};
}
inline EdgeKey edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}
inline int edge_a(EdgeKey e) { return static_cast<int>(e >> 32); }
inline int edge_b(EdgeKey e) { return static_cast<int>(e & 0xffffffffu); }

// splitmix64 finaliser: sample ids are dense and sequential, which a weak mix turns into long
// probe runs.
inline std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 27;
  x *= 0x94D049BB133111EBull;
  x ^= x >> 31;
  return x;
}
struct EdgeKeyHash {
  std::size_t operator()(EdgeKey e) const noexcept { return static_cast<std::size_t>(mix64(e)); }
};
// Unit normal of the plane of sample triangle p0 p1 p2 (ids sorted): the one formula for it, so
// the candidate test and the front test see the same vector bit for bit.
inline Vec3 plane_normal(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  const Vec3 w = (p1 - p0).cross(p2 - p0);
  return w / std::sqrt(w.squaredNorm());
}

// The candidate triangles at one edge ab, each as its third vertex and whether its outward
// normal is minus its plane normal (the normal itself is recomputed from the samples when the
// front test needs it: 24 bytes an edge instead of 152). Two on a manifold surface, rarely a
// few more while false candidates exist; beyond four only a count is kept, which is enough to
// know the edge is not a front edge.
struct EdgeTriangles {
  std::array<int, 4> third;
  unsigned char flipped = 0;  // bit i: triangle i's outward normal is -plane_normal
  unsigned char n = 0;
  int overflow = 0;
  void add(int c, bool flip) {
    if (n < 4) {
      third[n] = c;
      flipped = static_cast<unsigned char>(flip ? flipped | (1u << n) : flipped & ~(1u << n));
      ++n;
    } else {
      ++overflow;
    }
  }
  // Slot of the triangle with third vertex c, or -1 (not kept inline).
  int find(int c) const {
    for (int i = 0; i < n; ++i)
      if (third[i] == c) return i;
    return -1;
  }
  void remove(int c) {
    const int i = find(c);
    if (i < 0) {
      if (overflow > 0) --overflow;
      return;
    }
    --n;
    third[i] = third[n];
    const bool last = (flipped >> n) & 1u;
    flipped = static_cast<unsigned char>(last ? flipped | (1u << i) : flipped & ~(1u << i));
  }
  bool is_flipped(int i) const { return (flipped >> i) & 1u; }
  std::size_t size() const { return static_cast<std::size_t>(n + overflow); }
  bool empty() const { return size() == 0; }
  const int* begin() const { return third.data(); }
  const int* end() const { return third.data() + n; }
};

// The candidate triangles at each edge, by the edge's lower sample id: up to kInline edges in
// the sample's own slots (a sample is the lower end of about three candidate edges), the rest
// in a hash map. An index, not a hash: no probe runs to shift on insertion (a robin-hood table
// keyed this way spent a tenth of the sampling there), and the slots of the samples near the
// front, numbered closely, share cache lines. 116 bytes a sample, in chunks of 4096 samples.
class EdgeLists {
 public:
  static constexpr int kInline = 4;
  const EdgeTriangles* find(EdgeKey e) const { return const_cast<EdgeLists*>(this)->find(e); }
  EdgeTriangles* find(EdgeKey e) {
    const std::size_t a = static_cast<std::size_t>(edge_a(e));
    if ((a >> kChunkBits) >= chunks_.size()) return nullptr;
    Slots& s = slots(a);
    for (int i = 0; i < kInline; ++i)
      if (s.upper[i] == edge_b(e)) return &s.tris[i];
    if (s.spilled == 0) return nullptr;
    const auto it = spilled_.find(e);
    return it == spilled_.end() ? nullptr : &it.value();
  }
  // The list of edge e, empty when new; valid until the next call of get.
  EdgeTriangles& get(EdgeKey e) {
    if (EdgeTriangles* t = find(e)) return *t;
    const std::size_t a = static_cast<std::size_t>(edge_a(e));
    while ((a >> kChunkBits) >= chunks_.size()) chunks_.push_back(std::make_unique<Slots[]>(kChunk));
    Slots& s = slots(a);
    for (int i = 0; i < kInline; ++i)
      if (s.upper[i] < 0) {
        s.upper[i] = edge_b(e);
        s.tris[i] = EdgeTriangles();
        return s.tris[i];
      }
    ++s.spilled;
    return spilled_[e];
  }
  // Removes edge e's list, which exists.
  void erase(EdgeKey e) {
    Slots& s = slots(static_cast<std::size_t>(edge_a(e)));
    for (int i = 0; i < kInline; ++i)
      if (s.upper[i] == edge_b(e)) {
        s.upper[i] = -1;
        return;
      }
    spilled_.erase(e);
    --s.spilled;
  }

 private:
  static constexpr int kChunkBits = 12;
  static constexpr std::size_t kChunk = std::size_t(1) << kChunkBits;
  struct Slots {
    std::array<int, kInline> upper{-1, -1, -1, -1};  // the edges' upper sample ids; -1: free
    std::array<EdgeTriangles, kInline> tris{};
    int spilled = 0;  // edges of this lower id in spilled_
  };
  Slots& slots(std::size_t a) { return chunks_[a >> kChunkBits][a & (kChunk - 1)]; }
  std::vector<std::unique_ptr<Slots[]>> chunks_;
  tsl::robin_map<EdgeKey, EdgeTriangles, EdgeKeyHash> spilled_;
};

// A candidate surface triangle: small and restricted Delaunay (Algorithm 2).
struct Candidate {
  Vec3 normal;           // unit, oriented out of the skin body (the skin normal at z)
  Vec3 z;                // where its Voronoi edge meets the skin
  bool flipped = false;  // normal is -plane_normal of the sorted vertices
};

// Samples on the skin with their gamma-balls; a uniform grid answers "which samples are near".
struct Samples {
  std::vector<Vec3> pos;
  std::vector<Vec3> normal;
  std::vector<double> rho;
  std::vector<CellId> cell;   // mixed cell of the skin holding the sample
  std::vector<int> shell;
  std::vector<DT::Vertex_handle> vertex;
  double max_rho = 0;
  bool lipschitz_rho = true;  // rho is 1-Lipschitz on the skin only for shrink s = 1/2
  HashGrid grid;
  // True when x lies in the open gamma-ball of some sample or a sample lies in x's gamma-ball.
  bool in_union_of_balls(const Vec3& x, double rho_x, double gamma) const;
};

// Scaffold points (rub_scaffold.cpp): atom centres in the triangulation, not samples.
struct Scaffold {
  std::vector<Vec3> pos;
  HashGrid grid;
  double max_reach = 0;  // clearance * the largest rho seen: the grid search radius
};

struct State {
  const SkinModel& skin;
  RubParameters params;
  DT dt;
  Samples samples;
  Scaffold scaffold;
  std::array<DT::Vertex_handle, 8> far_vertices;  // the bounding cube's corners (kFarCorner)
  // The candidate triangles S_i: marked in the cells of the triangulation (facet_marked) and
  // listed at each of their edges.
  EdgeLists edge_triangles;
  std::deque<EdgeKey> front;
  RubStats stats;
  int current_shell = -1;
  unsigned int star_visit = 0;
  // Meshing in blocks: when set, a placement in the window's alarm zone is recorded in
  // overflow_points (the blocks to repair hold them) instead of stopping advance_front.
  bool record_overflow = false;
  std::vector<Vec3> overflow_points;
  // Scratch buffers reused by every insertion (allocation was a tenth of the run time).
  std::vector<DT::Facet> scratch_boundary, scratch_internal;
  std::vector<TriKey> scratch_dropped;  // candidate triangles an insertion destroys
  std::vector<DT::Cell_handle> scratch_cells, scratch_star, scratch_stack;

  State(const SkinModel& s, const RubParameters& p) : skin(s), params(p) {}
};

// Either side's bit: a new cell next to a surviving one does not have the mark yet.
inline bool facet_marked(const DT::Facet& f) {
  const DT::Cell_handle n = f.first->neighbor(f.second);
  return ((f.first->info().bits >> f.second) & 1u) || ((n->info().bits >> n->index(f.first)) & 1u);
}
inline void mark_facet(const DT::Facet& f, bool on) {
  const DT::Cell_handle n = f.first->neighbor(f.second);
  const int j = n->index(f.first);
  const unsigned char bi = static_cast<unsigned char>(1u << f.second), bj = static_cast<unsigned char>(1u << j);
  unsigned char& a = f.first->info().bits;
  unsigned char& b = n->info().bits;
  a = on ? (a | bi) : (a & ~bi);
  b = on ? (b | bj) : (b & ~bj);
}

// The restricted Delaunay tests' first filter, for facet i of finite cell c: its three vertices
// are samples (their ids in id), it is taken from the lower of its two cells (each facet once;
// either cell gives the same test bit for bit), and no edge reaches 2 epsilon/(1-epsilon)
// rho_abc, which a triangle within the circumradius bound of Lemma 2.1 cannot have (1% slack
// against rounding): most facets are rejected from their vertices alone.
inline bool small_sample_facet(const State& st, DT::Cell_handle c, int i, std::array<int, 3>& id) {
  for (int k = 0; k < 3; ++k) {
    id[k] = c->vertex((i + 1 + k) & 3)->info();
    if (!is_sample(id[k])) return false;
  }
  const DT::Cell_handle n = c->neighbor(i);
  if (!st.dt.is_infinite(n) && &*n < &*c) return false;
  const Samples& s = st.samples;
  const double eps = st.params.epsilon;
  const double bound = 2.02 * eps / (1.0 - eps) * std::min({s.rho[id[0]], s.rho[id[1]], s.rho[id[2]]});
  const double b2 = bound * bound;
  return (s.pos[id[0]] - s.pos[id[1]]).squaredNorm() < b2 && (s.pos[id[1]] - s.pos[id[2]]).squaredNorm() < b2 &&
         (s.pos[id[0]] - s.pos[id[2]]).squaredNorm() < b2;
}

// Operations of the algorithm, one source file each.
// rub_candidates.cpp: Algorithm 2 on the star of a new sample; removal of destroyed triangles.
void extract_candidate_triangles(State& st, DT::Vertex_handle v);
// Algorithm 2 on every facet of D_i at once, for a triangulation with no candidates yet: the
// small restricted facets become candidates, added (and their front edges queued) in the order
// of their keys. The same set as extracting star by star, with each facet tested once.
void extract_all_candidate_triangles(State& st);
// The restricted Delaunay test of a sample facet: circumradius below epsilon/(1-epsilon) rho_abc
// and its Voronoi edge meets the skin within reach_factor * rho_abc of the circumcentre
// (candidates: epsilon^2/2; the clean-up's wider window: epsilon). out gets the crossing nearest
// the circumcentre and the triangle's normal oriented like the skin's there.
bool restricted_crossing(const State& st, const DT::Facet& f, double reach_factor, Candidate& out);
bool is_candidate_facet(const State& st, const DT::Facet& f, Candidate& out);
// rub_front.cpp: front status of an edge; adding and removing candidates (marked facets only)
// in the edge lists, queueing the edges that become front edges.
bool is_front(const Samples& s, EdgeKey e, const EdgeTriangles& list);
bool is_front_edge(const State& st, EdgeKey e);
void add_candidate(State& st, const TriKey& key, bool flipped);
void remove_candidate(State& st, const TriKey& key);
// rub_point_placement.cpp: Section 3.3, a new sample for front edge ab (false when none fits).
bool locate_new_point(State& st, EdgeKey ab, Vec3& v, CellId& v_cell);
// rub_cleanup.cpp: the restricted Delaunay triangles of the samples, sorted by key, each with
// whether its outward normal is minus the plane normal of its sorted vertices. The same pass over
// the cells appends every finite cell to *tetrahedra, positively oriented (scaffold point k
// numbered samples + k, far point k samples + scaffold + k): the retained triangulation; none
// when tetrahedra is null.
// keep, when given, is asked first about each small facet's vertex ids (in any order): only the
// facets it keeps are tested.
std::vector<std::pair<TriKey, bool>> restricted_delaunay_triangles(
    const State& st, std::vector<std::array<int, 4>>* tetrahedra,
    const std::function<bool(int, int, int)>& keep = {});
// rub_scaffold.cpp: the atom centres and solvent points inserted before any sample (they keep
// conflict regions local), spatially sorted; a sample that comes within
// params.scaffold_clearance rho of one throws ScaffoldConflict.
struct ScaffoldConflict {};
struct ScaffoldPoints {
  std::vector<Point> points;
  double r_max = 0;  // the largest sphere-patch radius: sets the clearance grid's cells
};
ScaffoldPoints scaffold_points(const SkinModel& skin);
// Inserts the points of scaffold for which keep(point) holds (all when keep is empty).
void insert_scaffold(State& st, const ScaffoldPoints& scaffold, const std::function<bool(const Vec3&)>& keep = {});
void check_scaffold_clearance(const State& st, const Vec3& x, double rho);
// rub_mesher.cpp: the steps of Algorithm 1 that every way of meshing shares.
// The sample grid, the far points and (when given) the scaffold: an empty triangulation ready
// for the first sample.
void start_triangulation(State& st, const ScaffoldPoints* scaffold,
                         const std::function<bool(const Vec3&)>& keep_scaffold = {});
// Upper bound on insertions from the skin's area and gamma (RubParameters::max_insertions when set).
std::size_t insertion_bound(const SkinModel& skin, const RubParameters& params);
// An axis-aligned box lo <= x < hi (each coordinate); everything by default, empty() for none.
struct Box {
  Vec3 lo = Vec3::Constant(-HUGE_VAL), hi = Vec3::Constant(HUGE_VAL);
  static Box empty() { return {Vec3::Constant(HUGE_VAL), Vec3::Constant(-HUGE_VAL)}; }
  bool contains(const Vec3& x) const { return (x.array() >= lo.array()).all() && (x.array() < hi.array()).all(); }
  Box grown(double d) const { return {lo - Vec3::Constant(d), hi + Vec3::Constant(d)}; }
};
// The region in which the front may place samples (everywhere by default). A sample it would
// place outside that but inside the alarm box, where `sampled` holds (skin a finished block
// should have sampled), for a front edge with a sample inside the window, is an alarm
// (advance_front).
struct Window {
  Box box;
  Box alarm = Box::empty();
  std::function<bool(const Vec3&)> sampled;
  bool contains(const Vec3& x) const { return box.contains(x); }
  bool alarms(const Vec3& x) const { return alarm.contains(x) && (!sampled || sampled(x)); }
};
// A seed triangle at point seed (mixed cell c) of shell st.current_shell; false when its seed
// lies in the union of gamma-balls already.
bool seed_triangle(State& st, const Vec3& seed, CellId c);
// Pops front edges and places a sample for each until the front is empty (true); a sample that
// would fall outside the window is not placed. A sample in the alarm zone is recorded when
// State::record_overflow holds; otherwise its edge goes back to the front and the call returns
// false, for the caller to widen the window. progress, when set, is called every 4096 insertions.
bool advance_front(State& st, std::size_t bound, const Window& window, const std::function<void()>& progress);
// rub_delaunay.cpp: insertion with a hint near the front edge; returns the new vertex (null
// when x is a vertex already).
DT::Vertex_handle insert_sample(State& st, const Vec3& x, CellId cell, DT::Cell_handle hint);
// The same without Algorithm 2, into a triangulation with no candidate triangles: for a batch of
// samples whose candidates extract_all_candidate_triangles then finds once.
DT::Vertex_handle insert_sample_alone(State& st, const Vec3& x, CellId cell, DT::Cell_handle hint);
int add_sample(State& st, const Vec3& x, CellId cell);

}  // namespace skinmesh::surface::rub
