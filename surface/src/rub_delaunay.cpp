// Delaunay triangulation D_i of the samples (Section 3.4): each new sample is located from a
// hint cell next to its front edge, the conflict region is carved out and re-filled, and the
// candidate triangles destroyed with it are dropped before the new star is examined.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rub_state.hpp"

namespace skinmesh::surface::rub {

bool Samples::in_union_of_balls(const Vec3& x, double rho_x, double gamma) const {
  // rho is 1-Lipschitz, so a sample p with |x - p| < gamma rho(p) <= gamma (rho(x) + |x - p|)
  // lies within gamma rho(x) / (1 - gamma) of x: that radius bounds the search.
  // For s != 1/2 rho jumps across mixed-cell boundaries (not Lipschitz), so the search falls back
  // to the largest gamma-ball radius seen.
  const double reach = lipschitz_rho ? 1.01 * gamma * rho_x / (1.0 - gamma) : gamma * std::max(rho_x, max_rho);
  return grid.visit(x, reach, [&](int id) {
    const double rr = gamma * std::max(rho[id], rho_x);
    return (pos[id] - x).squaredNorm() < rr * rr;
  });
}

int add_sample(State& st, const Vec3& x, CellId cell) {
  Samples& s = st.samples;
  const int id = static_cast<int>(s.pos.size());
  s.pos.push_back(x);
  s.cell.push_back(cell);
  s.normal.push_back(st.skin.normal(x, cell));
  const double rho = st.skin.local_length_scale(x, cell);
  check_scaffold_clearance(st, x, rho);
  s.rho.push_back(rho);
  s.max_rho = std::max(s.max_rho, rho);
  s.shell.push_back(st.current_shell);
  s.vertex.emplace_back();
  s.grid.insert(id, x);
  return id;
}

namespace {

// Locates x and finds its conflict zone in D_i (left in st's scratch buffers); false when x is a
// vertex already.
bool find_conflict_zone(State& st, const Point& p, DT::Cell_handle hint) {
  DT::Locate_type lt;
  int li, lj;
  const DT::Cell_handle c = st.dt.locate(p, lt, li, lj, hint);
  if (lt == DT::VERTEX) return false;
  st.scratch_boundary.clear();
  st.scratch_internal.clear();
  st.scratch_cells.clear();
  if (st.dt.dimension() != 3) throw std::logic_error("RUB mesher: a sample inserted before the far points");
  st.dt.find_conflict_zone(p, c, st.scratch_boundary, st.scratch_cells, st.scratch_internal);
  return true;
}

// Replaces the zone just found by the star of the new sample x.
DT::Vertex_handle fill_conflict_zone(State& st, const Point& p, const Vec3& x, CellId cell) {
  const DT::Vertex_handle v = st.dt.fill_conflict_zone(p, st.scratch_boundary, st.scratch_cells);
  const int sid = add_sample(st, x, cell);
  v->info() = sid;
  st.samples.vertex[sid] = v;
  return v;
}

}  // namespace

DT::Vertex_handle insert_sample(State& st, const Vec3& x, CellId cell, DT::Cell_handle hint) {
  const Point p = point(x);
  if (!find_conflict_zone(st, p, hint)) return DT::Vertex_handle();
  // Triangles interior to the conflict region stop being Delaunay. CGAL lists an interior facet
  // from whichever of its two cells lies lower in memory, so the list's order changes from run
  // to run; the order of removal decides the front's, so they go in the order of their keys.
  auto& dropped = st.scratch_dropped;
  dropped.clear();
  for (const DT::Facet& f : st.scratch_internal) {
    if (!facet_marked(f)) continue;
    int id[3], n = 0;
    bool far = false;
    for (int i = 0; i < 4; ++i) {
      if (i == f.second) continue;
      const int info = f.first->vertex(i)->info();
      far |= !is_sample(info);
      id[n++] = info;
    }
    if (!far) dropped.push_back(tri_key(id[0], id[1], id[2]));
  }
  std::sort(dropped.begin(), dropped.end());
  for (const TriKey& key : dropped) remove_candidate(st, key);
  const DT::Vertex_handle v = fill_conflict_zone(st, p, x, cell);
  extract_candidate_triangles(st, v);
  return v;
}

DT::Vertex_handle insert_sample_alone(State& st, const Vec3& x, CellId cell, DT::Cell_handle hint) {
  const Point p = point(x);
  if (!find_conflict_zone(st, p, hint)) return DT::Vertex_handle();
  return fill_conflict_zone(st, p, x, cell);
}

}  // namespace skinmesh::surface::rub
