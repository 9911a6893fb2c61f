// Point placement for a front edge ab (Section 3.3). The restricted Voronoi edge of ab is
// replaced by its projection w'y' on the tangent plane at a: the line through the midpoint t of
// ab, perpendicular to ab. m' is where the boundaries of the gamma-balls of a and b meet over
// that line; v' = t + placement_factor |tm'| (the paper's (1 + sqrt 3)/2) on the side away from the candidate triangles, and v
// is v' projected onto the skin. v is rejected when it falls in the restricted union of balls.
#include <algorithm>
#include <cmath>

#include "rub_state.hpp"

namespace skinmesh::surface::rub {

namespace {

// Side (+1 or -1 along u) of the third vertex c of a candidate triangle abc.
double side_of_third(const State& st, int c, const Vec3& t, const Vec3& u) {
  return (st.samples.pos[c] - t).dot(u) >= 0 ? 1.0 : -1.0;
}

bool try_side(State& st, int a, const Vec3& t, const Vec3& u, double offset, Vec3& v, CellId& v_cell) {
  const Samples& s = st.samples;
  const Vec3 v_prime = t + offset * u;
  CellId c = s.cell[a];
  const double reach = s.rho[a];
  const auto proj = st.skin.project_along(v_prime, s.normal[a], reach, &c);
  if (!proj) return false;
  // A projection that jumps far is on another sheet of the skin: not this front's.
  if ((*proj - v_prime).norm() > 0.5 * s.rho[a]) return false;
  const double rho_v = st.skin.local_length_scale(*proj, c);
  if (s.in_union_of_balls(*proj, rho_v, st.params.gamma)) return false;
  v = *proj;
  v_cell = c;
  return true;
}

}  // namespace

bool locate_new_point(State& st, EdgeKey ab, Vec3& v, CellId& v_cell) {
  const EdgeTriangles* list = st.edge_triangles.find(ab);
  if (!list || list->empty()) return false;
  const int a = edge_a(ab), b = edge_b(ab);
  const Samples& s = st.samples;
  const Vec3 pa = s.pos[a], pb = s.pos[b];
  const Vec3 t = 0.5 * (pa + pb);
  const Vec3 dir = pb - pa;
  const double d = dir.norm();
  const Vec3 u = s.normal[a].cross(dir).normalized();
  // m': where the circles of radius gamma rho around a and b cross, seen from the line w'y'.
  const double ra = st.params.gamma * s.rho[a], rb = st.params.gamma * s.rho[b];
  const double x = (d * d + ra * ra - rb * rb) / (2.0 * d);
  const double h = std::sqrt(std::max(0.0, ra * ra - x * x));
  const double offset = st.params.placement_factor * h;

  // Away from the candidate triangles: opposite the third vertex when they all lie on one side.
  const EdgeTriangles& tris = *list;
  double side_sum = 0;
  for (const int c : tris) side_sum += side_of_third(st, c, t, u);
  const double side = side_sum > 0 ? -1.0 : 1.0;
  // When v' lands in the union of balls, walk on along w'y' towards w, as the paper argues v
  // exists between m and w; w is at least epsilon/(1-epsilon) rho from a and b.
  const double eps = st.params.epsilon;
  const double rho_ab = std::min(s.rho[a], s.rho[b]);
  const double step = 0.25 * st.params.gamma * rho_ab;
  const double far = eps / (1.0 - eps) * rho_ab + offset;
  for (double off = offset; off <= far; off += step) {
    if (try_side(st, a, t, u, side * off, v, v_cell)) return true;
    // A fold (candidates on both sides of ab): the other side too.
    if (tris.size() > 1 && try_side(st, a, t, u, -side * off, v, v_cell)) return true;
  }
  return false;
}

}  // namespace skinmesh::surface::rub
