// K_0 of the balls by CGAL's Fixed_alpha_shape_3 (filtered exact predicates): its simplex
// counts, body components (joined by its edges), complement components (exterior cells joined
// through exterior facets; every infinite cell is the outside) and probes from each exterior
// cell into the balls at its corners.
#include "alpha_complex.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Fixed_alpha_shape_3.h>
#include <CGAL/Fixed_alpha_shape_cell_base_3.h>
#include <CGAL/Fixed_alpha_shape_vertex_base_3.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

namespace skinmesh::surface {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using AVb = CGAL::Fixed_alpha_shape_vertex_base_3<
    K, CGAL::Triangulation_vertex_base_with_info_3<int, K, CGAL::Regular_triangulation_vertex_base_3<K>>>;
using ACb = CGAL::Fixed_alpha_shape_cell_base_3<
    K, CGAL::Triangulation_cell_base_with_info_3<int, K, CGAL::Regular_triangulation_cell_base_3<K>>>;
using ATds = CGAL::Triangulation_data_structure_3<AVb, ACb>;
using ART = CGAL::Regular_triangulation_3<K, ATds>;
using Alpha_shape = CGAL::Fixed_alpha_shape_3<ART>;

// Shell seeds are looked for among this many probes of each (complement, body component).
constexpr int kSeedProbes = 32;

}  // namespace

std::vector<int> label_roots(DisjointSets& sets, const std::vector<bool>& active, int& count) {
  std::vector<int> label(sets.size(), -1), root_label(sets.size(), -1);
  count = 0;
  for (std::size_t i = 0; i < sets.size(); ++i) {
    if (!active[i]) continue;
    const std::size_t r = sets.find(i);
    if (root_label[r] < 0) root_label[r] = count++;
    label[i] = root_label[r];
  }
  return label;
}

std::vector<AlphaProbe> select_probes(const std::vector<RawProbe>& raw, const std::vector<int>& ball_component) {
  std::map<std::pair<int, int>, int> seeds_per_shell;
  std::set<std::pair<int, int>> balls_seen;
  std::vector<AlphaProbe> probes;
  for (const RawProbe& r : raw) {
    if (ball_component[r.ball] < 0) continue;
    AlphaProbe p;
    p.outside = r.outside;
    p.ball = r.ball;
    p.complement = r.complement;
    p.tetrahedron = r.cell;
    int& seeds = seeds_per_shell[{r.complement, ball_component[r.ball]}];
    p.shell_seed = seeds < kSeedProbes;
    if (p.shell_seed) ++seeds;
    p.first_of_ball = balls_seen.insert({r.ball, r.complement}).second;
    if (p.shell_seed || p.first_of_ball) probes.push_back(p);
  }
  return probes;
}

AlphaComplex alpha_complex(const std::vector<Vec3>& centres, const std::vector<double>& weights) {
  AlphaComplex k0;
  const int nb = static_cast<int>(centres.size());
  std::vector<std::pair<ART::Weighted_point, int>> pts;
  pts.reserve(centres.size());
  double r_max = 0.0;
  for (int i = 0; i < nb; ++i) {
    pts.emplace_back(ART::Weighted_point(ART::Bare_point(centres[i].x(), centres[i].y(), centres[i].z()), weights[i]),
                     i);
    r_max = std::max(r_max, std::sqrt(weights[i]));
  }
  ART rt;
  rt.insert(pts.begin(), pts.end());
  pts = {};
  if (rt.dimension() < 3) {
    k0.flat = true;
    return k0;
  }
  Alpha_shape as(rt, 0.0);
  const auto in = [](auto cls) { return cls != Alpha_shape::EXTERIOR; };

  std::vector<bool> is_vertex(centres.size(), false);
  DisjointSets body(centres.size());
  for (auto v = as.finite_vertices_begin(); v != as.finite_vertices_end(); ++v)
    if (in(as.classify(v))) {
      ++k0.counts[0];
      is_vertex[v->info()] = true;
    }
  for (auto e = as.finite_edges_begin(); e != as.finite_edges_end(); ++e)
    if (in(as.classify(*e))) {
      ++k0.counts[1];
      body.unite(e->first->vertex(e->second)->info(), e->first->vertex(e->third)->info());
    }
  for (auto f = as.finite_facets_begin(); f != as.finite_facets_end(); ++f)
    if (in(as.classify(*f))) ++k0.counts[2];
  int ncell = 0;
  for (auto c = as.all_cells_begin(); c != as.all_cells_end(); ++c) c->info() = ncell++;
  std::vector<bool> exterior(ncell, false);
  for (auto c = as.all_cells_begin(); c != as.all_cells_end(); ++c) {
    const bool ext = as.is_infinite(c) || !in(as.classify(c));
    exterior[c->info()] = ext;
    if (!ext) ++k0.counts[3];
  }
  k0.ball_component = label_roots(body, is_vertex, k0.body_components);

  // Complement components: exterior cells joined through exterior facets; all infinite cells
  // are the outside, relabelled 0.
  DisjointSets comp(static_cast<std::size_t>(ncell));
  int first_inf = -1;
  for (auto c = as.all_cells_begin(); c != as.all_cells_end(); ++c) {
    if (!exterior[c->info()]) continue;
    if (as.is_infinite(c)) {
      if (first_inf < 0) first_inf = c->info();
      comp.unite(first_inf, c->info());
    }
    for (int i = 0; i < 4; ++i) {
      const auto nbh = c->neighbor(i);
      if (!exterior[nbh->info()]) continue;
      if (as.is_infinite(c, i) || !in(as.classify(std::make_pair(c, i)))) comp.unite(c->info(), nbh->info());
    }
  }
  std::vector<int> clabel = label_roots(comp, exterior, k0.complement_components);
  const int outside = clabel[first_inf];
  for (int& l : clabel)
    if (l == outside) l = 0;
    else if (l >= 0 && l < outside) l += 1;

  // One probe per corner of each exterior cell: from beyond an infinite cell's hull facet, or
  // from a finite cell's orthocentre (set later from the model, exact for a sliver).
  std::vector<RawProbe> raw;
  std::vector<std::array<int, 4>> tetrahedra;
  for (auto c = as.all_cells_begin(); c != as.all_cells_end(); ++c) {
    if (!exterior[c->info()]) continue;
    const int cc = clabel[c->info()];
    if (as.is_infinite(c)) {
      const int iv = c->index(as.infinite_vertex());
      const auto& p0 = c->vertex((iv + 1) & 3)->point().point();
      const auto& p1 = c->vertex((iv + 2) & 3)->point().point();
      const auto& p2 = c->vertex((iv + 3) & 3)->point().point();
      Vec3 a(p0.x(), p0.y(), p0.z()), b(p1.x(), p1.y(), p1.z()), d(p2.x(), p2.y(), p2.z());
      Vec3 n = (b - a).cross(d - a).normalized();
      // Orient away from the triangulation: the infinite vertex's side.
      const auto& q = c->neighbor(iv)->vertex(c->neighbor(iv)->index(c))->point().point();
      if (n.dot(Vec3(q.x(), q.y(), q.z()) - a) > 0) n = -n;
      for (int j = 1; j <= 3; ++j) {
        const auto vh = c->vertex((iv + j) & 3);
        const auto& pp = vh->point().point();
        raw.push_back({Vec3(pp.x(), pp.y(), pp.z()) + (r_max + 1.0) * n, vh->info(), cc, -1});
      }
    } else {
      std::array<int, 4> key{c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info()};
      std::sort(key.begin(), key.end());
      const int t = static_cast<int>(tetrahedra.size());
      tetrahedra.push_back(key);
      for (int j = 0; j < 4; ++j) raw.push_back({Vec3::Zero(), c->vertex(j)->info(), cc, t});
    }
  }

  k0.probes = select_probes(raw, k0.ball_component);
  // Only the tetrahedra of kept probes, renumbered.
  std::vector<int> kept(tetrahedra.size(), -1);
  for (AlphaProbe& p : k0.probes) {
    if (p.tetrahedron < 0) continue;
    int& t = kept[p.tetrahedron];
    if (t < 0) {
      t = static_cast<int>(k0.tetrahedra.size());
      k0.tetrahedra.push_back(tetrahedra[p.tetrahedron]);
    }
    p.tetrahedron = t;
  }
  return k0;
}

}  // namespace skinmesh::surface
