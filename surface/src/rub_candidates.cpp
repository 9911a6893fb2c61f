// Algorithm 2, ExtractCandidateTriangles: a Delaunay triangle abc of Star(v) is a candidate when
// it is small, R_abc < epsilon/(1-epsilon) rho_abc, and restricted: its Voronoi edge meets the
// skin at a point z with |oz| < epsilon^2/2 rho_abc (o its circumcentre), rho_abc = min rho.
#include <algorithm>
#include <cmath>

#include "rub_state.hpp"

namespace skinmesh::surface::rub {

namespace {

// Circumcentre and circumradius of triangle abc (relative to a, to keep digits).
bool circumcircle(const Vec3& a, const Vec3& b, const Vec3& c, Vec3& o, double& r, Vec3& n) {
  const Vec3 ab = b - a, ac = c - a;
  const Vec3 w = ab.cross(ac);
  const double w2 = w.squaredNorm();
  if (w2 == 0.0) return false;
  const Vec3 rel = (ac.squaredNorm() * w.cross(ab) + ab.squaredNorm() * ac.cross(w)) / (2.0 * w2);
  o = a + rel;
  r = rel.norm();
  n = w / std::sqrt(w2);
  return true;
}

}  // namespace

bool is_candidate_facet(State& st, const DT::Facet& f, Candidate& out) {
  int id[3], n = 0;
  for (int i = 0; i < 4; ++i) {
    if (i == f.second) continue;
    const int info = f.first->vertex(i)->info();
    if (info < 0) return false;  // a far point: never part of the skin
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
  const double reach = 0.5 * eps * eps * rho_abc;
  const double lo = std::max(t1, -reach), hi = std::min(t2, reach);
  if (!(lo < hi)) return false;
  const Vec3 pa = o + lo * nrm, pb = o + hi * nrm;
  const auto roots = st.skin.segment_intersections(pa, pb, s.cell[id[0]]);
  if (roots.empty()) return false;
  // The crossing nearest o.
  double best = HUGE_VAL, tz = 0;
  for (double t : roots) {
    const double tt = lo + t * (hi - lo);
    if (std::abs(tt) < best) {
      best = std::abs(tt);
      tz = tt;
    }
  }
  out.z = o + tz * nrm;
  const Vec3 g = st.skin.normal(out.z, st.skin.locate(out.z, s.cell[id[0]]));
  out.normal = nrm.dot(g) >= 0 ? nrm : Vec3(-nrm);
  return true;
}

void remove_candidate(State& st, const TriKey& key) {
  if (st.candidates.erase(key) == 0) return;
  const EdgeKey edges[3] = {edge_key(key[0], key[1]), edge_key(key[1], key[2]), edge_key(key[0], key[2])};
  for (EdgeKey e : edges) {
    auto it = st.edge_triangles.find(e);
    if (it == st.edge_triangles.end()) continue;
    auto& list = it->second;
    list.remove(key);
    if (list.empty()) st.edge_triangles.erase(it);
    else if (is_front_edge(st, e)) st.front.push_back(e);
  }
}

void extract_candidate_triangles(State& st, DT::Vertex_handle v) {
  auto& star = st.scratch_star;
  star.clear();
  st.dt.finite_incident_cells(v, std::back_inserter(star));
  const int vid = v->info();
  const unsigned int visit = ++st.star_visit;
  for (const DT::Cell_handle& c : star) {
    c->info().visit = visit;
    for (int i = 0; i < 4; ++i) {
      const int a = c->vertex((i + 1) & 3)->info(), b = c->vertex((i + 2) & 3)->info(), d = c->vertex((i + 3) & 3)->info();
      if (a < 0 || b < 0 || d < 0) continue;
      // Triangles through v are new; only the link triangles (opposite v) can be candidates already.
      const bool through_v = a == vid || b == vid || d == vid;
      // A triangle through v lies between two cells of the star: examine it from the first one
      // scanned (star order is deterministic; addresses are not).
      if (through_v && c->neighbor(i)->info().visit == visit) continue;
      const TriKey key = tri_key(a, b, d);
      Candidate cand;
      const DT::Facet f(c, i);
      // A link facet's candidate mark survives in the cell outside the carved region.
      const bool was = !through_v && facet_marked(f);
      if (is_candidate_facet(st, f, cand)) {
        mark_facet(f, true);
        st.candidates[key] = cand;
        if (!was) {
          st.edge_triangles[edge_key(key[0], key[1])].add(key);
          st.edge_triangles[edge_key(key[1], key[2])].add(key);
          st.edge_triangles[edge_key(key[0], key[2])].add(key);
          push_front_edges_of(st, key);
        }
      } else if (was) {
        mark_facet(f, false);
        remove_candidate(st, key);
      }
    }
  }
}

}  // namespace skinmesh::surface::rub
