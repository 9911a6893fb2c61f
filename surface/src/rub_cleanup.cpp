// Clean-up (end of Section 3.5): once the front is empty the samples are an epsilon-sampling and
// the mesh is their restricted Delaunay triangulation: the Delaunay triangles whose Voronoi edge
// meets the skin. Lemma 2.1 bounds their circumradius by epsilon/(1-epsilon) rho_abc, which
// filters the triangulation cheaply; the crossing itself is searched within epsilon rho_abc of
// the circumcentre (Lemma 2.2 puts it within epsilon^2/2 rho_abc; the wider window keeps
// triangles that miss that bound by rounding, as happens at the sampling's limit).
#include <algorithm>

#include "rub_state.hpp"

namespace skinmesh::surface::rub {

namespace {

// Orientation of candidate triangle key as its edge list records it (1 flipped, 0 not), or -1
// when the list does not hold it (beyond the four kept per edge).
int recorded_orientation(const State& st, const TriKey& key) {
  const auto it = st.edge_triangles.find(edge_key(key[0], key[1]));
  if (it == st.edge_triangles.end()) return -1;
  const int i = it->second.find(key[2]);
  return i < 0 ? -1 : it->second.is_flipped(i) ? 1 : 0;
}

}  // namespace

std::vector<std::pair<TriKey, bool>> restricted_delaunay_triangles(const State& st) {
  const double eps = st.params.epsilon;
  // A triangle with an edge of 2 epsilon/(1-epsilon) rho_max or longer fails the circumradius
  // bound for any rho: most facets (the big ones inside and outside) are rejected from their
  // vertex coordinates alone (1 % slack against rounding).
  const double reach = 2.02 * eps / (1.0 - eps) * st.samples.max_rho;
  const double reach2 = reach * reach;
  std::vector<std::pair<TriKey, bool>> out;
  for (auto f = st.dt.finite_facets_begin(); f != st.dt.finite_facets_end(); ++f) {
    const DT::Cell_handle c = f->first;
    const DT::Vertex_handle v0 = c->vertex((f->second + 1) & 3), v1 = c->vertex((f->second + 2) & 3),
                            v2 = c->vertex((f->second + 3) & 3);
    const bool marked = facet_marked(*f);
    if (!marked && (CGAL::squared_distance(v0->point(), v1->point()) >= reach2 ||
                    CGAL::squared_distance(v1->point(), v2->point()) >= reach2 ||
                    CGAL::squared_distance(v0->point(), v2->point()) >= reach2))
      continue;
    if (v0->info() < 0 || v1->info() < 0 || v2->info() < 0) continue;
    const TriKey key = tri_key(v0->info(), v1->info(), v2->info());
    // A candidate is current (every facet whose Voronoi edge changed was re-tested): its
    // crossing lies in the narrow window, so it is also the nearest one in the wide window and
    // only its orientation is needed, which its edge list keeps.
    if (const int recorded = marked ? recorded_orientation(st, key) : -1; recorded >= 0) {
      out.emplace_back(key, recorded == 1);
      continue;
    }
    Candidate cd;
    if (!restricted_crossing(st, *f, eps, cd) && !(marked && is_candidate_facet(st, *f, cd))) continue;
    out.emplace_back(key, cd.flipped);
  }
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  return out;
}

}  // namespace skinmesh::surface::rub
