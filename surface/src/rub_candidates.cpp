// Algorithm 2, ExtractCandidateTriangles: a Delaunay triangle abc of Star(v) is a candidate when
// it is small, R_abc < epsilon/(1-epsilon) rho_abc, and restricted: its Voronoi edge meets the
// skin at a point z with |oz| < epsilon^2/2 rho_abc (o its circumcentre), rho_abc = min rho.
#include <algorithm>
#include <cmath>

#include "rub_state.hpp"

namespace skinmesh::surface::rub {

namespace {

// Circumcentre and circumradius of triangle abc (relative to a, to keep digits), and its
// plane normal.
bool circumcircle(const Vec3& a, const Vec3& b, const Vec3& c, Vec3& o, double& r, Vec3& n) {
  const Vec3 ab = b - a, ac = c - a;
  const Vec3 w = ab.cross(ac);
  const double w2 = w.squaredNorm();
  if (w2 == 0.0) return false;
  const Vec3 rel = (ac.squaredNorm() * w.cross(ab) + ab.squaredNorm() * ac.cross(w)) / (2.0 * w2);
  o = a + rel;
  r = rel.norm();
  n = plane_normal(a, b, c);
  return true;
}

// The finite cells incident to v in the order CGAL's finite_incident_cells lists them (the order
// decides which cell examines a facet two star cells share, so it is kept), found with the cells'
// visit stamps instead of CGAL's conflict flags: no allocation and no clearing pass.
void collect_star(State& st, DT::Vertex_handle v, unsigned int stamp, std::vector<DT::Cell_handle>& star) {
  auto& stack = st.scratch_stack;
  star.clear();
  stack.clear();
  const auto discover = [&](DT::Cell_handle c) {
    c->info().visit = stamp;
    stack.push_back(c);
    if (!st.dt.is_infinite(c)) star.push_back(c);
  };
  discover(v->cell());
  while (!stack.empty()) {
    const DT::Cell_handle c = stack.back();
    stack.pop_back();
    for (int i = 0; i < 4; ++i) {
      if (c->vertex(i) == v) continue;
      const DT::Cell_handle next = c->neighbor(i);
      if (next->info().visit != stamp) discover(next);
    }
  }
}

}  // namespace

bool restricted_crossing(const State& st, const DT::Facet& f, double reach_factor, Candidate& out) {
  int id[3], n = 0;
  for (int i = 0; i < 4; ++i) {
    if (i == f.second) continue;
    const int info = f.first->vertex(i)->info();
    if (!is_sample(info)) return false;  // a far or scaffold point: never part of the skin
    id[n++] = info;
  }
  // Sorted ids: the same triangle seen from either cell is computed bit for bit alike.
  std::sort(id, id + 3);
  const Samples& s = st.samples;
  if (s.shell[id[0]] != s.shell[id[1]] || s.shell[id[0]] != s.shell[id[2]]) return false;
  const double rho_abc = std::min({s.rho[id[0]], s.rho[id[1]], s.rho[id[2]]});
  const double eps = st.params.epsilon;
  Vec3 o, nrm;
  double r;
  if (!circumcircle(s.pos[id[0]], s.pos[id[1]], s.pos[id[2]], o, r, nrm)) return false;
  if (!(r < eps / (1.0 - eps) * rho_abc)) return false;

  // The Voronoi edge of abc lies on the line o + t nrm between the circumcentres of its two
  // cells; the far points keep every sample facet between two finite cells.
  const DT::Cell_handle c1 = f.first, c2 = f.first->neighbor(f.second);
  if (st.dt.is_infinite(c1) || st.dt.is_infinite(c2)) return false;
  double t1 = (vec(c1->circumcenter()) - o).dot(nrm), t2 = (vec(c2->circumcenter()) - o).dot(nrm);
  if (t1 > t2) std::swap(t1, t2);
  const double reach = reach_factor * rho_abc;
  const double lo = std::max(t1, -reach), hi = std::min(t2, reach);
  if (!(lo < hi)) return false;
  const Vec3 pa = o + lo * nrm, pb = o + hi * nrm;
  thread_local std::vector<CellId> cells;  // reused: this runs for every small facet
  thread_local std::vector<double> roots;
  st.skin.segment_intersections(pa, pb, s.cell[id[0]], roots, &cells);
  if (roots.empty()) return false;
  // The crossing nearest o.
  double best = HUGE_VAL, tz = 0;
  CellId cz = cells[0];
  for (std::size_t k = 0; k < roots.size(); ++k) {
    const double tt = lo + roots[k] * (hi - lo);
    if (std::abs(tt) < best) {
      best = std::abs(tt);
      tz = tt;
      cz = cells[k];
    }
  }
  out.z = o + tz * nrm;
  // The skin is C^1, so the normal from the crossing's own cell is the one a locate would give.
  const Vec3 g = st.skin.normal(out.z, cz);
  out.flipped = nrm.dot(g) < 0;
  out.normal = out.flipped ? Vec3(-nrm) : nrm;
  return true;
}

bool is_candidate_facet(const State& st, const DT::Facet& f, Candidate& out) {
  const double eps = st.params.epsilon;
  return restricted_crossing(st, f, 0.5 * eps * eps, out);
}

void extract_candidate_triangles(State& st, DT::Vertex_handle v) {
  auto& star = st.scratch_star;
  // Two stamps: the star's search marks its cells with the first, the scan below with the second.
  collect_star(st, v, ++st.star_visit, star);
  const unsigned int visit = ++st.star_visit;
  // A triangle vab is a candidate only if its circumradius, at least |va|/2, is below
  // epsilon/(1-epsilon) rho_vab <= epsilon/(1-epsilon) rho_v: most triangles through v fail on
  // an edge length alone, before any sample data is read (1% slack against rounding).
  const double eps = st.params.epsilon;
  const double reach = 2.02 * eps / (1.0 - eps) * st.samples.rho[v->info()];
  const double reach2 = reach * reach;
  const Point& pv = v->point();
  for (const DT::Cell_handle& c : star) {
    c->info().visit = visit;
    const int iv = c->index(v);
    bool near[4];
    for (int j = 0; j < 4; ++j) {
      const DT::Vertex_handle x = c->vertex(j);
      near[j] = j != iv && is_sample(x->info()) && CGAL::squared_distance(x->point(), pv) < reach2;
    }
    for (int i = 0; i < 4; ++i) {
      const DT::Facet f(c, i);
      // The link triangle (opposite v) existed before, and its Voronoi edge only shrank with
      // the insertion, so if it was not a candidate it cannot have become one: only a marked
      // one is examined again. Triangles through v are new.
      const bool through_v = i != iv;
      bool was = false;
      if (through_v) {
        bool small = true;
        for (int j = 0; j < 4; ++j)
          if (j != i && j != iv) small = small && near[j];
        if (!small) continue;
        // It lies between two cells of the star: examine it from the first one scanned (star
        // order is deterministic; addresses are not).
        if (c->neighbor(i)->info().visit == visit) continue;
      } else {
        was = facet_marked(f);
        if (!was) continue;
      }
      const TriKey key = tri_key(c->vertex((i + 1) & 3)->info(), c->vertex((i + 2) & 3)->info(),
                                 c->vertex((i + 3) & 3)->info());
      Candidate cand;
      if (is_candidate_facet(st, f, cand)) {
        // A link facet's mark survives in the cell outside the carved region; the new cell
        // gets it too.
        mark_facet(f, true);
        if (!was) add_candidate(st, key, cand.flipped);
      } else if (was) {
        mark_facet(f, false);
        remove_candidate(st, key);
      }
    }
  }
}

void extract_all_candidate_triangles(State& st) {
  std::vector<std::pair<TriKey, bool>> found;  // sorted below: the cells' order does not matter
  for (auto c = st.dt.finite_cells_begin(); c != st.dt.finite_cells_end(); ++c) {
    for (int i = 0; i < 4; ++i) {
      std::array<int, 3> id;
      if (!small_sample_facet(st, c, i, id)) continue;
      const DT::Facet f(c, i);
      Candidate cand;
      if (!is_candidate_facet(st, f, cand)) continue;
      mark_facet(f, true);
      found.emplace_back(tri_key(id[0], id[1], id[2]), cand.flipped);
    }
  }
  std::sort(found.begin(), found.end());
  for (const auto& [key, flipped] : found) add_candidate(st, key, flipped);
}

}  // namespace skinmesh::surface::rub
