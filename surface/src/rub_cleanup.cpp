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
  std::vector<std::pair<TriKey, Candidate>> out;
  for (auto f = st.dt.finite_facets_begin(); f != st.dt.finite_facets_end(); ++f) {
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
