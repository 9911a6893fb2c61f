// Clean-up (end of Section 3.5): once the front is empty the samples are an epsilon-sampling and
// the mesh is their restricted Delaunay triangulation: the Delaunay triangles whose Voronoi edge
// meets the skin. Lemma 2.1 bounds their circumradius by epsilon/(1-epsilon) rho_abc, which
// filters the triangulation cheaply; the crossing itself is searched within epsilon rho_abc of
// the circumcentre (Lemma 2.2 puts it within epsilon^2/2 rho_abc; the wider window keeps
// triangles that miss that bound by rounding, as happens at the sampling's limit).
#include <algorithm>
#include <cmath>

#include "rub_state.hpp"

namespace skinmesh::surface::rub {

std::vector<std::pair<TriKey, Candidate>> restricted_delaunay_triangles(State& st) {
  const Samples& s = st.samples;
  const double eps = st.params.epsilon;
  std::vector<std::pair<TriKey, Candidate>> out;
  for (auto f = st.dt.finite_facets_begin(); f != st.dt.finite_facets_end(); ++f) {
    int id[3], n = 0;
    for (int i = 0; i < 4; ++i)
      if (i != f->second) id[n++] = f->first->vertex(i)->info();
    if (id[0] < 0 || id[1] < 0 || id[2] < 0) continue;
    if (s.shell[id[0]] != s.shell[id[1]] || s.shell[id[0]] != s.shell[id[2]]) continue;
    const TriKey key = tri_key(id[0], id[1], id[2]);
    if (facet_marked(*f)) {
      out.emplace_back(key, st.candidates.at(key));
      continue;
    }
    const double rho_abc = std::min({s.rho[id[0]], s.rho[id[1]], s.rho[id[2]]});
    const Vec3 &a = s.pos[id[0]], &b = s.pos[id[1]], &c = s.pos[id[2]];
    const Vec3 w = (b - a).cross(c - a);
    const double w2 = w.squaredNorm();
    if (w2 == 0.0) continue;
    const Vec3 rel = ((c - a).squaredNorm() * w.cross(b - a) + (b - a).squaredNorm() * (c - a).cross(w)) / (2.0 * w2);
    if (!(rel.norm() < eps / (1.0 - eps) * rho_abc)) continue;
    const Vec3 o = a + rel, nrm = w / std::sqrt(w2);
    const DT::Cell_handle c1 = f->first, c2 = f->first->neighbor(f->second);
    if (st.dt.is_infinite(c1) || st.dt.is_infinite(c2)) continue;
    double t1 = (vec(c1->circumcenter()) - o).dot(nrm), t2 = (vec(c2->circumcenter()) - o).dot(nrm);
    if (t1 > t2) std::swap(t1, t2);
    const double reach = eps * rho_abc;
    const double lo = std::max(t1, -reach), hi = std::min(t2, reach);
    if (!(lo < hi)) continue;
    const auto roots = st.skin.segment_intersections(o + lo * nrm, o + hi * nrm, s.cell[id[0]]);
    if (roots.empty()) continue;
    double best = HUGE_VAL, tz = 0;
    for (double t : roots) {
      const double tt = lo + t * (hi - lo);
      if (std::abs(tt) < best) {
        best = std::abs(tt);
        tz = tt;
      }
    }
    Candidate cd;
    cd.z = o + tz * nrm;
    const Vec3 g = st.skin.normal(cd.z, st.skin.locate(cd.z, s.cell[id[0]]));
    cd.normal = nrm.dot(g) >= 0 ? nrm : Vec3(-nrm);
    out.emplace_back(key, cd);
  }
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  return out;
}

}  // namespace skinmesh::surface::rub
