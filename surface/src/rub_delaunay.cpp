// Delaunay triangulation D_i of the samples (Section 3.4): each new sample is located from a
// hint cell next to its front edge, the conflict region is carved out and re-filled, and the
// candidate triangles destroyed with it are dropped before the new star is examined.
#include <cmath>

#include "rub_state.hpp"

namespace skinmesh::surface::rub {

std::uint64_t Samples::grid_key(const Vec3& x) const {
  auto q = [&](double c) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(c / grid_h)) + (1 << 20)) & 0x1fffff; };
  return (q(x.x()) << 42) | (q(x.y()) << 21) | q(x.z());
}

void Samples::add_to_grid(int id) { grid[grid_key(pos[id])].push_back(id); }

bool Samples::in_union_of_balls(const Vec3& x, double rho_x, double gamma) const {
  // rho is 1-Lipschitz, so a sample p with |x - p| < gamma rho(p) <= gamma (rho(x) + |x - p|)
  // lies within gamma rho(x) / (1 - gamma) of x: that radius bounds the search.
  const double reach = 1.01 * gamma * rho_x / (1.0 - gamma);
  const int r = static_cast<int>(std::ceil(reach / grid_h));
  const Vec3 base = x / grid_h;
  const std::int64_t bx = static_cast<std::int64_t>(std::floor(base.x()));
  const std::int64_t by = static_cast<std::int64_t>(std::floor(base.y()));
  const std::int64_t bz = static_cast<std::int64_t>(std::floor(base.z()));
  for (std::int64_t i = bx - r; i <= bx + r; ++i)
    for (std::int64_t j = by - r; j <= by + r; ++j)
      for (std::int64_t k = bz - r; k <= bz + r; ++k) {
        const std::uint64_t key = ((static_cast<std::uint64_t>(i + (1 << 20)) & 0x1fffff) << 42) |
                                  ((static_cast<std::uint64_t>(j + (1 << 20)) & 0x1fffff) << 21) |
                                  (static_cast<std::uint64_t>(k + (1 << 20)) & 0x1fffff);
        const auto it = grid.find(key);
        if (it == grid.end()) continue;
        for (int id : it->second) {
          const double d2 = (pos[id] - x).squaredNorm();
          const double rr = gamma * std::max(rho[id], rho_x);
          if (d2 < rr * rr) return true;
        }
      }
  return false;
}

int add_sample(State& st, const Vec3& x, CellId cell) {
  Samples& s = st.samples;
  const int id = static_cast<int>(s.pos.size());
  s.pos.push_back(x);
  s.cell.push_back(cell);
  s.normal.push_back(st.skin.normal(x, cell));
  const double rho = st.skin.local_length_scale(x, cell);
  s.rho.push_back(rho);
  s.max_rho = std::max(s.max_rho, rho);
  s.shell.push_back(st.current_shell);
  s.vertex.emplace_back();
  s.add_to_grid(id);
  return id;
}

DT::Vertex_handle insert_sample(State& st, const Vec3& x, CellId cell, DT::Cell_handle hint) {
  const Point p = point(x);
  DT::Locate_type lt;
  int li, lj;
  const DT::Cell_handle c = st.dt.locate(p, lt, li, lj, hint);
  if (lt == DT::VERTEX) return DT::Vertex_handle();
  std::vector<DT::Facet> boundary, internal;
  std::vector<DT::Cell_handle> cells;
  boundary.reserve(64);
  internal.reserve(128);
  cells.reserve(64);
  st.dt.find_conflicts(p, c, std::back_inserter(boundary), std::back_inserter(cells), std::back_inserter(internal));
  // Triangles interior to the conflict region stop being Delaunay.
  for (const DT::Facet& f : internal) {
    if (!facet_marked(f)) continue;
    int id[3], n = 0;
    bool far = false;
    for (int i = 0; i < 4; ++i) {
      if (i == f.second) continue;
      const int info = f.first->vertex(i)->info();
      far |= info < 0;
      id[n++] = info;
    }
    if (!far) remove_candidate(st, tri_key(id[0], id[1], id[2]));
  }
  const DT::Vertex_handle v = st.dt.insert_in_hole(p, cells.begin(), cells.end(), boundary.front().first, boundary.front().second);
  const int sid = add_sample(st, x, cell);
  v->info() = sid;
  st.samples.vertex[sid] = v;
  extract_candidate_triangles(st, v);
  return v;
}

}  // namespace skinmesh::surface::rub
