// Clean-up (end of Section 3.5): once the front is empty the samples are an epsilon-sampling and
// the mesh is their restricted Delaunay triangulation: the Delaunay triangles whose Voronoi edge
// meets the skin. Lemma 2.1 bounds their circumradius by epsilon/(1-epsilon) rho_abc, which
// filters the triangulation cheaply; the crossing itself is searched within epsilon rho_abc of
// the circumcentre (Lemma 2.2 puts it within epsilon^2/2 rho_abc; the wider window keeps
// triangles that miss that bound by rounding, as happens at the sampling's limit).
#include <algorithm>
#include <stdexcept>

#include "rub_state.hpp"

namespace skinmesh::surface::rub {

namespace {

// Orientation of candidate triangle key as its edge list records it (1 flipped, 0 not), or -1
// when the list does not hold it (beyond the four kept per edge).
int recorded_orientation(const State& st, const TriKey& key) {
  const EdgeTriangles* list = st.edge_triangles.find(edge_key(key[0], key[1]));
  if (!list) return -1;
  const int i = list->find(key[2]);
  return i < 0 ? -1 : list->is_flipped(i) ? 1 : 0;
}

// Output index of a far point: after the samples and the scaffold points.
int far_index(const State& st, DT::Vertex_handle v) {
  const int first = static_cast<int>(st.samples.pos.size() + st.scaffold.pos.size());
  for (int k = 0; k < 8; ++k) {
    if (st.far_vertices[k] == v) return first + k;
  }
  throw std::logic_error("RUB clean-up: a vertex with no index in the retained triangulation");
}

}  // namespace

std::vector<std::pair<TriKey, bool>> restricted_delaunay_triangles(const State& st,
                                                                   std::vector<std::array<int, 4>>* tetrahedra,
                                                                   const std::function<bool(int, int, int)>& keep) {
  const int n_samples = static_cast<int>(st.samples.pos.size());
  const double eps = st.params.epsilon;
  std::vector<std::pair<TriKey, bool>> out;
  for (auto c = st.dt.finite_cells_begin(); c != st.dt.finite_cells_end(); ++c) {
    if (tetrahedra) {
      std::array<int, 4> t;  // samples first, then scaffold point k as n_samples + k, then the corners
      for (int k = 0; k < 4; ++k) {
        const int info = c->vertex(k)->info();
        t[k] = is_sample(info) ? info : is_scaffold(info) ? n_samples + scaffold_index(info) : far_index(st, c->vertex(k));
      }
      tetrahedra->push_back(t);  // CGAL's cells are positively oriented
    }
    for (int i = 0; i < 4; ++i) {
      // Candidates are small, so they pass the filter too.
      std::array<int, 3> id;
      if (!small_sample_facet(st, c, i, id)) continue;
      const int a = id[0], b = id[1], d = id[2];
      if (keep && !keep(a, b, d)) continue;
      const DT::Facet f(c, i);
      const bool marked = facet_marked(f);
      const TriKey key = tri_key(a, b, d);
      // A candidate is current (every facet whose Voronoi edge changed was re-tested): its
      // crossing lies in the narrow window, so it is also the nearest one in the wide window and
      // only its orientation is needed, which its edge list keeps.
      if (const int recorded = marked ? recorded_orientation(st, key) : -1; recorded >= 0) {
        out.emplace_back(key, recorded == 1);
        continue;
      }
      Candidate cd;
      if (!restricted_crossing(st, f, eps, cd) && !(marked && is_candidate_facet(st, f, cd))) continue;
      out.emplace_back(key, cd.flipped);
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  return out;
}

}  // namespace skinmesh::surface::rub
