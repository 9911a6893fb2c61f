// Clean-up (end of Section 3.5): once the front is empty the samples are an epsilon-sampling and
// the mesh is their restricted Delaunay triangulation: the Delaunay triangles whose Voronoi edge
// meets the skin. Lemma 2.1 bounds their circumradius by epsilon/(1-epsilon) rho_abc, which
// filters the triangulation cheaply; the crossing itself is searched within epsilon rho_abc of
// the circumcentre (Lemma 2.2 puts it within epsilon^2/2 rho_abc; the wider window keeps
// triangles that miss that bound by rounding, as happens at the sampling's limit).
#include <algorithm>

#include "rub_state.hpp"

namespace skinmesh::surface::rub {

std::vector<std::pair<TriKey, Candidate>> restricted_delaunay_triangles(State& st) {
  const double eps = st.params.epsilon;
  // A triangle with an edge of 2 epsilon/(1-epsilon) rho_max or longer fails the circumradius
  // bound for any rho: most facets (the big ones inside and outside) are rejected from their
  // vertex coordinates alone (1 % slack against rounding).
  const double reach = 2.02 * eps / (1.0 - eps) * st.samples.max_rho;
  const double reach2 = reach * reach;
  std::vector<std::pair<TriKey, Candidate>> out;
  for (auto f = st.dt.finite_facets_begin(); f != st.dt.finite_facets_end(); ++f) {
    const DT::Cell_handle c = f->first;
    const Point& p0 = c->vertex((f->second + 1) & 3)->point();
    const Point& p1 = c->vertex((f->second + 2) & 3)->point();
    const Point& p2 = c->vertex((f->second + 3) & 3)->point();
    if (!facet_marked(*f) && (CGAL::squared_distance(p0, p1) >= reach2 || CGAL::squared_distance(p1, p2) >= reach2 ||
                              CGAL::squared_distance(p0, p2) >= reach2))
      continue;
    Candidate cd;
    // A candidate passed the narrow window; the wide one finds the same crossing, and a
    // candidate is kept even if rounding loses it there.
    if (!restricted_crossing(st, *f, eps, cd) && !(facet_marked(*f) && is_candidate_facet(st, *f, cd))) continue;
    int id[3], n = 0;
    for (int i = 0; i < 4; ++i)
      if (i != f->second) id[n++] = f->first->vertex(i)->info();
    out.emplace_back(tri_key(id[0], id[1], id[2]), cd);
  }
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  return out;
}

}  // namespace skinmesh::surface::rub
