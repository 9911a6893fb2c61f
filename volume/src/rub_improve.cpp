// Sliver removal and mesh improvement after the Delaunay refinement, in the spirit of Klingner
// and Shewchuk's aggressive improvement (IMR 2007): every tet that misses a target is attacked
// by edge removal (the edge's ring re-triangulated optimally, Shewchuk's dynamic programme), a
// 2-3 flip of a face, smoothing of a free vertex, and the insertion of a new vertex in a small
// cavity around it. An operation is kept only when the worst tet it touches improves, so the
// worst quality never drops. Kept surface triangles are never flipped away (constrained faces),
// domain points never move, and new points are strictly inside a region.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <tsl/robin_set.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "rub_triangulation.hpp"
#include "tet_faces.hpp"
#include "tet_shape.hpp"

namespace skinmesh::volume::detail::rub {

namespace {

using Tet = std::array<int, 4>;
constexpr int kMaxRing = 12;         // edge removal on edges of at most this many tets
constexpr double kGain = 1e-6;       // an operation must raise the worst quality by this much
constexpr std::size_t kMaxCavity = 48;  // tets a vertex insertion may replace
constexpr int kSmoothingSteps = 24;  // hill-climbing steps per smoothing or insertion

// What a good tet is: the stage's targets. Quality q >= 1 meets all of them; below 1 it is the
// factor by which the tet misses the worst one (dihedral angles, radius-edge ratio and, when
// max_volume > 0, volume).
struct Goal {
  double min_dihedral = 15.0, max_dihedral = 150.0, radius_edge = 2.0, max_volume = 0.0;
  double operator()(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) const {
    const TetShape s = tet_shape({a, b, c, d});
    if (!(s.volume > 0.0)) return -1.0;
    double q = s.min_dihedral / min_dihedral;
    q = std::min(q, (180.0 - s.max_dihedral) / (180.0 - max_dihedral));
    if (max_volume > 0.0) q = std::min(q, max_volume / s.volume);
    return std::min(q, radius_edge / s.radius_edge);
  }
};

struct FaceHash {
  std::size_t operator()(const std::array<int, 3>& f) const {
    std::uint64_t h = static_cast<std::uint32_t>(f[0]);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(f[1]);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(f[2]);
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

std::array<int, 3> face_key(int a, int b, int c) {
  std::array<int, 3> k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}

// A tet of a vertex's star, or of a cavity's new star: `tet` with its vertex at `slot` being the
// point whose position is optimised.
struct LinkTet {
  Tet tet;
  int slot;
};

class Improver {
 public:
  Improver(const Domain& domain, const VolumeParameters& params, std::size_t fixed, std::vector<Vec3>& points,
           std::vector<Tet>& tets)
      : p_(points), tets_(tets), fixed_(fixed) {
    goal_.min_dihedral = params.min_dihedral > 0.0 ? params.min_dihedral : 1e-3;
    goal_.max_dihedral = params.max_dihedral > 0.0 ? params.max_dihedral : 179.999;
    goal_.radius_edge = params.radius_edge;
    goal_.max_volume = params.max_volume;
    for (std::size_t t = 0; t < domain.outer_first; ++t) {
      const auto& tri = domain.triangles[t];
      constrained_.insert(face_key(tri[0], tri[1], tri[2]));
    }
    incident_.resize(p_.size());
    alive_.assign(tets_.size(), 1);
    q_.resize(tets_.size());
    for (std::size_t t = 0; t < tets_.size(); ++t) {
      for (int v : tets_[t]) incident_[v].push_back(static_cast<int>(t));
      q_[t] = quality(tets_[t]);
    }
  }

  ImproveStats run(std::size_t max_passes) {
    stats_.bad_before = count_bad();
    for (std::size_t pass = 0; pass < max_passes; ++pass) {
      std::vector<int> bad;
      for (std::size_t t = 0; t < tets_.size(); ++t) {
        if (alive_[t] && q_[t] < 1.0) bad.push_back(static_cast<int>(t));
      }
      if (bad.empty()) break;
      std::sort(bad.begin(), bad.end(), [this](int a, int b) { return q_[a] < q_[b]; });
      ++stats_.passes;
      std::size_t changed = 0;
      for (int t : bad) {
        if (alive_[t] && q_[t] < 1.0 && improve_tet(t)) ++changed;
      }
      if (changed == 0) break;

    }
    stats_.bad_after = count_bad();
    compact();
    return stats_;
  }

 private:
  double quality(const Tet& t) const { return goal_(p_[t[0]], p_[t[1]], p_[t[2]], p_[t[3]]); }
  double quality_at(const LinkTet& l, const Vec3& x) const {
    std::array<const Vec3*, 4> c;
    for (int k = 0; k < 4; ++k) c[k] = k == l.slot ? &x : &p_[l.tet[k]];
    return goal_(*c[0], *c[1], *c[2], *c[3]);
  }
  double worst_at(const std::vector<LinkTet>& link, const Vec3& x) const {
    double worst = std::numeric_limits<double>::infinity();
    for (const LinkTet& l : link) worst = std::min(worst, quality_at(l, x));
    return worst;
  }
  // Exact orientation: the final word on a tet's validity, since slivers are nearly flat.
  bool positive(const Tet& t) const {
    auto pt = [this](int v) { return K::Point_3(p_[v].x(), p_[v].y(), p_[v].z()); };
    return CGAL::orientation(pt(t[0]), pt(t[1]), pt(t[2]), pt(t[3])) == CGAL::POSITIVE;
  }
  bool contains(const Tet& t, int v) const { return t[0] == v || t[1] == v || t[2] == v || t[3] == v; }
  bool is_constrained(int a, int b, int c) const { return constrained_.count(face_key(a, b, c)) > 0; }

  std::size_t count_bad() const {
    std::size_t n = 0;
    for (std::size_t t = 0; t < tets_.size(); ++t) n += alive_[t] && q_[t] < 1.0;
    return n;
  }

  int add_tet(const Tet& t) {
    int id;
    if (!free_.empty()) {
      id = free_.back();
      free_.pop_back();
      tets_[id] = t;
      alive_[id] = 1;
      q_[id] = quality(t);
    } else {
      id = static_cast<int>(tets_.size());
      tets_.push_back(t);
      alive_.push_back(1);
      q_.push_back(quality(t));
    }
    for (int v : t) incident_[v].push_back(id);
    return id;
  }
  void remove_tet(int id) {
    for (int v : tets_[id]) {
      auto& list = incident_[v];
      const auto it = std::find(list.begin(), list.end(), id);
      *it = list.back();
      list.pop_back();
    }
    alive_[id] = 0;
    free_.push_back(id);
  }

  // The tet other than t with face (a, b, c), or -1 on the mesh's boundary.
  int across(int t, int a, int b, int c) const {
    for (int u : incident_[a]) {
      if (u != t && contains(tets_[u], b) && contains(tets_[u], c)) return u;
    }
    return -1;
  }

  bool improve_tet(int t) {
    const Tet tet = tets_[t];
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) {
        if (remove_edge(tet[i], tet[j])) return true;
      }
    }
    for (int f = 0; f < 4; ++f) {
      if (flip_23(t, f)) return true;
    }
    for (int v : tet) {
      if (smooth(v)) return true;
    }
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) {
        if (collapse_edge(tet[i], tet[j]) || collapse_edge(tet[j], tet[i])) return true;
      }
    }
    if (insert_vertex(t)) return true;
    // Last: the free vertices of the neighbours, whose moves reshape the cavity around t.
    for (int f = 0; f < 4; ++f) {
      const int u = across(t, tet[kTetFace[f][0]], tet[kTetFace[f][1]], tet[kTetFace[f][2]]);
      if (u < 0) continue;
      for (int v : tets_[u]) {
        if (!contains(tet, v) && smooth(v)) return true;
      }
    }
    return false;
  }

  // Edge removal: the tets around edge ab replaced by the best triangulation of its ring.
  bool remove_edge(int a, int b) {
    std::vector<int> ring_tets;
    for (int u : incident_[a]) {
      if (contains(tets_[u], b)) ring_tets.push_back(u);
    }
    const int m = static_cast<int>(ring_tets.size());
    if (m < 3 || m > kMaxRing) return false;
    // Ring order: in each tet (a, b, x, y) listed with positive orientation, y follows x.
    int next_of[kMaxRing][2] = {};
    double old_worst = std::numeric_limits<double>::infinity();
    for (int k = 0; k < m; ++k) {
      const Tet& t = tets_[ring_tets[k]];
      old_worst = std::min(old_worst, q_[ring_tets[k]]);
      int ia = 0, ib = 0;
      for (int i = 0; i < 4; ++i) {
        if (t[i] == a) ia = i;
        if (t[i] == b) ib = i;
      }
      int rest[2], n = 0;
      for (int i = 0; i < 4; ++i) {
        if (i != ia && i != ib) rest[n++] = i;
      }
      // The permutation (ia, ib, rest0, rest1) of (0, 1, 2, 3): even keeps the orientation.
      const int perm[4] = {ia, ib, rest[0], rest[1]};
      int inversions = 0;
      for (int i = 0; i < 4; ++i) {
        for (int j = i + 1; j < 4; ++j) inversions += perm[i] > perm[j];
      }
      const int x = t[rest[0]], y = t[rest[1]];
      next_of[k][0] = inversions % 2 == 0 ? x : y;
      next_of[k][1] = inversions % 2 == 0 ? y : x;
    }
    int ring[kMaxRing];
    ring[0] = next_of[0][0];
    for (int k = 1; k < m; ++k) {
      int found = -1;
      for (int j = 0; j < m; ++j) {
        if (next_of[j][0] == ring[k - 1]) found = next_of[j][1];
      }
      if (found < 0) return false;  // the ring is open: ab is on the mesh's boundary
      ring[k] = found;
    }
    {
      int last = -1;
      for (int j = 0; j < m; ++j) {
        if (next_of[j][0] == ring[m - 1]) last = next_of[j][1];
      }
      if (last != ring[0]) return false;
    }
    for (int k = 0; k < m; ++k) {
      if (is_constrained(a, b, ring[k])) return false;  // ab is an edge of the kept surface
    }
    // best[i][j]: the best worst-quality of a triangulation of ring polygon i..j (j - i >= 2).
    double best[kMaxRing][kMaxRing];
    int split[kMaxRing][kMaxRing];
    for (int i = 0; i + 1 < m; ++i) best[i][i + 1] = std::numeric_limits<double>::infinity();
    for (int len = 2; len < m; ++len) {
      for (int i = 0; i + len < m; ++i) {
        const int j = i + len;
        best[i][j] = -std::numeric_limits<double>::infinity();
        for (int k = i + 1; k < j; ++k) {
          const double qa = goal_(p_[a], p_[ring[i]], p_[ring[k]], p_[ring[j]]);
          const double qb = goal_(p_[b], p_[ring[j]], p_[ring[k]], p_[ring[i]]);
          const double q = std::min({best[i][k], best[k][j], qa, qb});
          if (q > best[i][j]) {
            best[i][j] = q;
            split[i][j] = k;
          }
        }
      }
    }
    if (!(best[0][m - 1] > old_worst + kGain) || best[0][m - 1] <= 0.0) return false;
    std::vector<Tet> created;
    std::vector<std::pair<int, int>> stack{{0, m - 1}};
    while (!stack.empty()) {
      const auto [i, j] = stack.back();
      stack.pop_back();
      if (j - i < 2) continue;
      const int k = split[i][j];
      created.push_back({a, ring[i], ring[k], ring[j]});
      created.push_back({b, ring[j], ring[k], ring[i]});
      stack.push_back({i, k});
      stack.push_back({k, j});
    }
    for (const Tet& t : created) {
      if (!positive(t)) return false;
    }
    for (int u : ring_tets) remove_tet(u);
    for (const Tet& t : created) add_tet(t);
    ++stats_.edge_removals;
    return true;
  }

  // 2-3 flip: face f of tet t and the tet across it become three tets around the edge joining
  // their apexes.
  bool flip_23(int t, int f) {
    const Tet tet = tets_[t];
    const int apex = tet[f];
    int a = tet[kTetFace[f][0]], b = tet[kTetFace[f][1]], c = tet[kTetFace[f][2]];
    if (is_constrained(a, b, c)) return false;
    const int u = across(t, a, b, c);
    if (u < 0) return false;
    int other = -1;
    for (int v : tets_[u]) {
      if (v != a && v != b && v != c) other = v;
    }
    // (a, b, c, apex) positively oriented: the face as listed points out of t, away from apex.
    std::swap(b, c);
    const Tet created[3] = {{a, b, other, apex}, {b, c, other, apex}, {c, a, other, apex}};
    const double old_worst = std::min(q_[t], q_[u]);
    double new_worst = std::numeric_limits<double>::infinity();
    for (const Tet& n : created) new_worst = std::min(new_worst, quality(n));
    if (!(new_worst > old_worst + kGain) || new_worst <= 0.0) return false;
    for (const Tet& n : created) {
      if (!positive(n)) return false;
    }
    remove_tet(t);
    remove_tet(u);
    for (const Tet& n : created) add_tet(n);
    ++stats_.face_flips;
    return true;
  }

  // Edge collapse: free vertex a merged into b (its tets with b vanish, the others take b for
  // a), when the link condition holds (no vertex or edge of both links outside the edge's own)
  // and the worst tet gets better. Removes the short edges that no move or flip can lengthen.
  bool collapse_edge(int a, int b) {
    if (static_cast<std::size_t>(a) < fixed_) return false;
    std::vector<int> ring, others;
    double old_worst = std::numeric_limits<double>::infinity();
    for (int u : incident_[a]) {
      (contains(tets_[u], b) ? ring : others).push_back(u);
      old_worst = std::min(old_worst, q_[u]);
    }
    if (ring.empty()) return false;
    auto in_ring = [&](int x, int y) {
      for (int u : ring) {
        if (contains(tets_[u], x) && contains(tets_[u], y)) return true;
      }
      return false;
    };
    auto b_has = [&](int x, int y) {
      for (int u : incident_[b]) {
        if (contains(tets_[u], x) && (y < 0 || contains(tets_[u], y))) return true;
      }
      return false;
    };
    std::vector<Tet> created;
    double new_worst = std::numeric_limits<double>::infinity();
    for (int u : others) {
      Tet t = tets_[u];
      int rest[3], n = 0;
      for (int k = 0; k < 4; ++k) {
        if (t[k] == a) t[k] = b;
        else rest[n++] = t[k];
      }
      for (int k = 0; k < 3; ++k) {
        const int x = rest[k], y = rest[(k + 1) % 3];
        if (b_has(x, -1) && !in_ring(x, x)) return false;  // a vertex of both links, not of the edge's
        if (b_has(x, y) && !in_ring(x, y)) return false;   // an edge of both links, not of the edge's
      }
      new_worst = std::min(new_worst, quality(t));
      if (!(new_worst > old_worst + kGain)) return false;
      created.push_back(t);
    }
    for (const Tet& t : created) {
      if (!positive(t)) return false;
    }
    const std::vector<int> star = incident_[a];
    for (int u : star) remove_tet(u);
    for (const Tet& t : created) add_tet(t);
    ++stats_.collapses;
    return true;
  }

  // Moves x to raise the worst quality of the link (nonsmooth hill climbing, after Freitag and
  // Ollivier-Gooch): each step follows the mean of the normalised gradients of the nearly worst
  // tets (the worst one's alone when they disagree) and keeps the best of a few step lengths.
  double optimise(const std::vector<LinkTet>& link, Vec3& x) const {
    double worst = worst_at(link, x);
    double length = 0.0;
    Vec3 centroid = Vec3::Zero();
    int count = 0;
    for (const LinkTet& l : link) {
      for (int k = 0; k < 4; ++k) {
        if (k == l.slot) continue;
        length += (p_[l.tet[k]] - x).norm();
        centroid += p_[l.tet[k]];
        ++count;
      }
    }
    length /= count;
    centroid /= count;
    if (const double q = worst_at(link, centroid); q > worst) {
      worst = q;
      x = centroid;
    }
    std::vector<double> q(link.size());
    for (int step = 0; step < kSmoothingSteps; ++step) {
      for (std::size_t i = 0; i < link.size(); ++i) q[i] = quality_at(link[i], x);
      const double h = 1e-5 * length;
      auto gradient_of = [&](const LinkTet& l) {
        Vec3 g;
        for (int axis = 0; axis < 3; ++axis) {
          Vec3 plus = x, minus = x;
          plus[axis] += h;
          minus[axis] -= h;
          g[axis] = (quality_at(l, plus) - quality_at(l, minus)) / (2.0 * h);
        }
        return g;
      };
      const std::size_t weakest = static_cast<std::size_t>(std::min_element(q.begin(), q.end()) - q.begin());
      const Vec3 g_weakest = gradient_of(link[weakest]);
      if (!(g_weakest.norm() > 0.0)) break;
      Vec3 mean = Vec3::Zero();
      std::vector<Vec3> active;
      for (std::size_t i = 0; i < link.size(); ++i) {
        if (q[i] > worst + 0.02 * std::abs(worst) + 1e-3) continue;
        const Vec3 g = i == weakest ? g_weakest : gradient_of(link[i]);
        if (g.norm() > 0.0) {
          active.push_back(g.normalized());
          mean += active.back();
        }
      }
      Vec3 direction = g_weakest.normalized();
      if (mean.norm() > 0.0) {
        const Vec3 m = mean.normalized();
        bool ascent = true;
        for (const Vec3& g : active) ascent &= g.dot(m) > 0.0;
        if (ascent) direction = m;
      }
      double best = worst;
      Vec3 best_x = x;
      for (double alpha : {0.4, 0.2, 0.1, 0.05, 0.02, 0.005}) {
        const Vec3 y = x + alpha * length * direction;
        const double qy = worst_at(link, y);
        if (qy > best) {
          best = qy;
          best_x = y;
        }
      }
      if (!(best > worst + kGain)) break;
      worst = best;
      x = best_x;
    }
    return worst;
  }

  bool smooth(int v) {
    if (static_cast<std::size_t>(v) < fixed_) return false;
    std::vector<LinkTet> link;
    double old_worst = std::numeric_limits<double>::infinity();
    for (int u : incident_[v]) {
      const Tet& t = tets_[u];
      const int slot = static_cast<int>(std::find(t.begin(), t.end(), v) - t.begin());
      link.push_back({t, slot});
      old_worst = std::min(old_worst, q_[u]);
    }
    Vec3 x = p_[v];
    const double new_worst = optimise(link, x);
    if (!(new_worst > old_worst + kGain) || new_worst <= 0.0) return false;
    const Vec3 old = p_[v];
    p_[v] = x;
    for (int u : incident_[v]) {
      if (!positive(tets_[u])) {
        p_[v] = old;
        return false;
      }
    }
    for (int u : incident_[v]) q_[u] = quality(tets_[u]);
    ++stats_.smoothings;
    return true;
  }

  // A new vertex in a cavity around t (t and its neighbours across unconstrained faces, one
  // ring and then two), placed by optimisation; its star is the cavity's boundary faces.
  bool insert_vertex(int t) {
    std::vector<int> cavity{t};
    for (int ring = 0; ring < 3; ++ring) {
      const std::size_t grown = cavity.size();
      for (std::size_t i = 0; i < grown; ++i) {
        const Tet c = tets_[cavity[i]];
        for (int f = 0; f < 4; ++f) {
          const int a = c[kTetFace[f][0]], b = c[kTetFace[f][1]], d = c[kTetFace[f][2]];
          if (is_constrained(a, b, d)) continue;
          const int u = across(cavity[i], a, b, d);
          if (u >= 0 && std::find(cavity.begin(), cavity.end(), u) == cavity.end()) cavity.push_back(u);
        }
      }
      if (cavity.size() > grown && insert_in_cavity(t, cavity, {})) return true;
    }
    // Then Delaunay cavities: for an apex above each kept surface face of t, the tets whose
    // circumspheres hold it (not across a kept face), star-shaped from it in a Delaunay mesh.
    for (const Vec3& apex : apexes_over_faces(t)) {
      std::vector<int> conflict{t};
      for (std::size_t i = 0; i < conflict.size() && conflict.size() < kMaxCavity; ++i) {
        const Tet c = tets_[conflict[i]];
        for (int f = 0; f < 4; ++f) {
          const int a = c[kTetFace[f][0]], b = c[kTetFace[f][1]], d = c[kTetFace[f][2]];
          if (is_constrained(a, b, d)) continue;
          const int u = across(conflict[i], a, b, d);
          if (u < 0 || std::find(conflict.begin(), conflict.end(), u) != conflict.end()) continue;
          if (in_circumsphere(tets_[u], apex)) conflict.push_back(u);
        }
      }
      if (conflict.size() < kMaxCavity && insert_in_cavity(t, conflict, {apex})) return true;
    }
    return false;
  }

  // Apexes of regular tets standing on t's faces that are kept surface triangles, on t's side,
  // and their mean.
  std::vector<Vec3> apexes_over_faces(int t) const {
    std::vector<Vec3> apexes;
    const Tet& tet = tets_[t];
    for (int f = 0; f < 4; ++f) {
      const int a = tet[kTetFace[f][0]], b = tet[kTetFace[f][1]], c = tet[kTetFace[f][2]];
      if (!is_constrained(a, b, c)) continue;
      const Vec3 n = (p_[b] - p_[a]).cross(p_[c] - p_[a]).normalized();  // out of t
      const double edge = ((p_[b] - p_[a]).norm() + (p_[c] - p_[b]).norm() + (p_[a] - p_[c]).norm()) / 3.0;
      apexes.push_back((p_[a] + p_[b] + p_[c]) / 3.0 - 0.8165 * edge * n);
    }
    if (apexes.size() > 1) {
      Vec3 mean = Vec3::Zero();
      for (const Vec3& x : apexes) mean += x;
      apexes.push_back(mean / static_cast<double>(apexes.size()));
    }
    return apexes;
  }

  bool in_circumsphere(const Tet& t, const Vec3& x) const {
    const Vec3 e1 = p_[t[1]] - p_[t[0]], e2 = p_[t[2]] - p_[t[0]], e3 = p_[t[3]] - p_[t[0]];
    const double det = e1.dot(e2.cross(e3));
    if (!(std::abs(det) > 0.0)) return true;
    const Vec3 offset = (e1.squaredNorm() * e2.cross(e3) + e2.squaredNorm() * e3.cross(e1) +
                         e3.squaredNorm() * e1.cross(e2)) / (2.0 * det);
    return (x - p_[t[0]] - offset).squaredNorm() < offset.squaredNorm();
  }

  bool insert_in_cavity(int t, const std::vector<int>& cavity, std::vector<Vec3> starts) {
    double old_worst = std::numeric_limits<double>::infinity();
    for (int u : cavity) old_worst = std::min(old_worst, q_[u]);
    // The new star: each cavity tet's faces that are not shared with another cavity tet.
    std::vector<LinkTet> link;
    for (int u : cavity) {
      const Tet& c = tets_[u];
      for (int f = 0; f < 4; ++f) {
        const int x = c[kTetFace[f][0]], y = c[kTetFace[f][1]], z = c[kTetFace[f][2]];
        bool inner = false;
        for (int w : cavity) inner |= w != u && contains(tets_[w], x) && contains(tets_[w], y) && contains(tets_[w], z);
        if (!inner) link.push_back({c, f});
      }
    }
    // Starting points: t's centroid, and above each boundary face of t the apex that would make
    // a regular tet on it (on the cavity's side); the best one that sees every face is optimised.
    Vec3 centroid = Vec3::Zero();
    for (int v : tets_[t]) centroid += 0.25 * p_[v];
    starts.push_back(centroid);
    for (const LinkTet& l : link) {
      if (!contains(tets_[t], l.tet[0]) || !contains(tets_[t], l.tet[1]) || !contains(tets_[t], l.tet[2]) ||
          !contains(tets_[t], l.tet[3]))
        continue;
      const Vec3& x = p_[l.tet[kTetFace[l.slot][0]]];
      const Vec3& y = p_[l.tet[kTetFace[l.slot][1]]];
      const Vec3& z = p_[l.tet[kTetFace[l.slot][2]]];
      const Vec3 n = (y - x).cross(z - x).normalized();  // out of t
      const double edge = ((y - x).norm() + (z - y).norm() + (x - z).norm()) / 3.0;
      starts.push_back((x + y + z) / 3.0 - 0.8165 * edge * n);
    }
    if (starts.size() > 2) {
      Vec3 mean = Vec3::Zero();
      for (std::size_t i = 1; i < starts.size(); ++i) mean += starts[i];
      starts.push_back(mean / static_cast<double>(starts.size() - 1));
    }
    Vec3 x = centroid;
    double start_worst = 0.0;
    for (const Vec3& s : starts) {
      const double q = worst_at(link, s);
      if (q > start_worst) {
        start_worst = q;
        x = s;
      }
    }
    if (start_worst <= 0.0) return false;  // no starting point sees every face
    const double new_worst = optimise(link, x);
    if (!(new_worst > old_worst + kGain) || new_worst <= 0.0) return false;
    const int v = static_cast<int>(p_.size());
    p_.push_back(x);
    incident_.emplace_back();
    std::vector<Tet> created;
    for (LinkTet l : link) {
      l.tet[l.slot] = v;
      created.push_back(l.tet);
    }
    for (const Tet& n : created) {
      if (!positive(n)) {
        p_.pop_back();
        incident_.pop_back();
        return false;
      }
    }
    for (int u : cavity) remove_tet(u);
    for (const Tet& n : created) add_tet(n);
    ++stats_.insertions;
    return true;
  }

  // Drops dead tets and the free points no tet uses any more (collapsed), renumbering the rest.
  void compact() {
    std::vector<Tet> kept;
    kept.reserve(tets_.size() - free_.size());
    for (std::size_t t = 0; t < tets_.size(); ++t) {
      if (alive_[t]) kept.push_back(tets_[t]);
    }
    tets_ = std::move(kept);
    std::vector<int> new_index(p_.size(), -1);
    for (std::size_t v = 0; v < fixed_; ++v) new_index[v] = static_cast<int>(v);
    for (const Tet& t : tets_) {
      for (int v : t) {
        if (static_cast<std::size_t>(v) >= fixed_) new_index[v] = 0;
      }
    }
    std::size_t next = fixed_;
    for (std::size_t v = fixed_; v < p_.size(); ++v) {
      if (new_index[v] < 0) continue;
      new_index[v] = static_cast<int>(next);
      p_[next++] = p_[v];
    }
    p_.resize(next);
    for (Tet& t : tets_) {
      for (int& v : t) v = new_index[v];
    }
  }

  std::vector<Vec3>& p_;
  std::vector<Tet>& tets_;
  std::size_t fixed_;
  Goal goal_;
  tsl::robin_set<std::array<int, 3>, FaceHash> constrained_;
  std::vector<std::vector<int>> incident_;
  std::vector<char> alive_;
  std::vector<double> q_;
  std::vector<int> free_;
  ImproveStats stats_;
};

}  // namespace

ImproveStats improve(const Domain& domain, const VolumeParameters& params, std::size_t fixed_points,
                     std::vector<Vec3>& points, std::vector<std::array<int, 4>>& tets) {
  Improver improver(domain, params, fixed_points, points, tets);
  return improver.run(params.rub_improvement_passes);
}

}  // namespace skinmesh::volume::detail::rub
