// The front (Section 3.2): edges of candidate triangles that are dangling, or shared by two
// candidates whose normals differ by more than 90 degrees. The queue holds edges lazily: an
// edge is re-checked when it is popped.
#include "rub_state.hpp"

namespace skinmesh::surface::rub {

namespace {

// Outward normal of the candidate triangle (a, b, third i) of the edge list.
Vec3 candidate_normal(const Samples& s, int a, int b, const EdgeTriangles& list, int i) {
  const TriKey k = tri_key(a, b, list.third[i]);
  const Vec3 n = plane_normal(s.pos[k[0]], s.pos[k[1]], s.pos[k[2]]);
  return list.is_flipped(i) ? Vec3(-n) : n;
}

int third_vertex(const TriKey& key, EdgeKey e) {
  const int a = edge_a(e), b = edge_b(e);
  return key[0] != a && key[0] != b ? key[0] : (key[1] != a && key[1] != b ? key[1] : key[2]);
}

}  // namespace

bool is_front(const Samples& s, EdgeKey e, const EdgeTriangles& list) {
  if (list.size() == 1) return true;
  if (list.size() == 2 && list.n == 2) {
    const int a = edge_a(e), b = edge_b(e);
    return candidate_normal(s, a, b, list, 0).dot(candidate_normal(s, a, b, list, 1)) < 0.0;
  }
  return false;
}

bool is_front_edge(const State& st, EdgeKey e) {
  const EdgeTriangles* list = st.edge_triangles.find(e);
  return list && is_front(st.samples, e, *list);
}

void add_candidate(State& st, const TriKey& key, bool flipped) {
  const EdgeKey edges[3] = {edge_key(key[0], key[1]), edge_key(key[1], key[2]), edge_key(key[0], key[2])};
  for (EdgeKey e : edges) {
    EdgeTriangles& list = st.edge_triangles.get(e);
    list.add(third_vertex(key, e), flipped);
    if (is_front(st.samples, e, list)) st.front.push_back(e);
  }
}

void remove_candidate(State& st, const TriKey& key) {
  const EdgeKey edges[3] = {edge_key(key[0], key[1]), edge_key(key[1], key[2]), edge_key(key[0], key[2])};
  for (EdgeKey e : edges) {
    EdgeTriangles* list = st.edge_triangles.find(e);
    if (!list) continue;
    list->remove(third_vertex(key, e));
    if (list->empty()) st.edge_triangles.erase(e);
    else if (is_front(st.samples, e, *list)) st.front.push_back(e);
  }
}

}  // namespace skinmesh::surface::rub
