// The front (Section 3.2): edges of candidate triangles that are dangling, or shared by two
// candidates whose normals differ by more than 90 degrees. The queue holds edges lazily: an
// edge is re-checked when it is popped.
#include "rub_state.hpp"

namespace skinmesh::surface::rub {

bool is_front(const EdgeTriangles& list) {
  if (list.size() == 1) return true;
  if (list.size() == 2 && list.n == 2) return list.normal[0].dot(list.normal[1]) < 0.0;
  return false;
}

bool is_front_edge(const State& st, EdgeKey e) {
  const auto it = st.edge_triangles.find(e);
  return it != st.edge_triangles.end() && is_front(it->second);
}

void add_candidate(State& st, const TriKey& key, const Vec3& normal) {
  const EdgeKey edges[3] = {edge_key(key[0], key[1]), edge_key(key[1], key[2]), edge_key(key[0], key[2])};
  for (EdgeKey e : edges) {
    EdgeTriangles& list = st.edge_triangles[e];
    list.add(key, normal);
    if (is_front(list)) st.front.push_back(e);
  }
}

void remove_candidate(State& st, const TriKey& key) {
  const EdgeKey edges[3] = {edge_key(key[0], key[1]), edge_key(key[1], key[2]), edge_key(key[0], key[2])};
  for (EdgeKey e : edges) {
    auto it = st.edge_triangles.find(e);
    if (it == st.edge_triangles.end()) continue;
    EdgeTriangles& list = it->second;
    list.remove(key);
    if (list.empty()) st.edge_triangles.erase(it);
    else if (is_front(list)) st.front.push_back(e);
  }
}

}  // namespace skinmesh::surface::rub
