// The hand-off from the surface mesher to the volume stage: the retained Delaunay triangulation
// (all finite cells over samples, scaffold and far points) becomes a CGAL triangulation by
// linking its cells, not by inserting its points again; the outer boundary's points go in, the
// far points and the vertices the domain drops (filled cavities) go out.
#include <CGAL/spatial_sort.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "rub_triangulation.hpp"

namespace skinmesh::volume::detail::rub {

namespace {

using Cell_handle = DT::Cell_handle;
using Vertex_handle = DT::Vertex_handle;

// A face of a cell, keyed by the sorted retained ids of its vertices (-1 for the infinite one).
struct FaceRef {
  std::array<int, 3> key;
  Cell_handle cell;
  int index;  // the face opposite vertex `index` of cell
  bool operator<(const FaceRef& o) const { return key < o.key; }
};

FaceRef face_of(const Cell_handle& c, int k) {
  std::array<int, 3> key;
  for (int j = 0; j < 3; ++j) key[j] = c->vertex((k + 1 + j) % 4)->info();
  std::sort(key.begin(), key.end());
  return {key, c, k};
}

// Pairs equal keys as neighbours; returns the faces left alone. Throws on a face used thrice.
std::vector<FaceRef> pair_faces(DT& dt, std::vector<FaceRef>& faces) {
  std::sort(faces.begin(), faces.end());
  std::vector<FaceRef> single;
  for (std::size_t i = 0; i < faces.size();) {
    if (i + 1 < faces.size() && faces[i + 1].key == faces[i].key) {
      if (i + 2 < faces.size() && faces[i + 2].key == faces[i].key) {
        throw VolumeError("rub: the retained triangulation has a face shared by three tetrahedra");
      }
      dt.tds().set_adjacency(faces[i].cell, faces[i].index, faces[i + 1].cell, faces[i + 1].index);
      i += 2;
    } else {
      single.push_back(faces[i++]);
    }
  }
  return single;
}

// Builds dt's data structure from the tetrahedra (positively oriented, over `vertex`, whose info
// holds each vertex's retained id), closed by infinite cells on the hull facets.
void link_cells(DT& dt, const std::vector<Vertex_handle>& vertex, const std::vector<std::array<int, 4>>& tetrahedra) {
  auto& tds = dt.tds();
  std::vector<FaceRef> faces;
  faces.reserve(4 * tetrahedra.size());
  for (const auto& t : tetrahedra) {
    const Cell_handle c = tds.create_cell(vertex[t[0]], vertex[t[1]], vertex[t[2]], vertex[t[3]]);
    for (int k = 0; k < 4; ++k) {
      if (vertex[t[k]]->cell() == Cell_handle()) vertex[t[k]]->set_cell(c);
      faces.push_back(face_of(c, k));
    }
  }
  const std::vector<FaceRef> hull = pair_faces(dt, faces);
  // Each hull facet gets an infinite cell, its vertices listed so that it is oriented as CGAL
  // orients infinite cells (the infinite vertex in place of the missing fourth point).
  const Vertex_handle infinite = dt.infinite_vertex();
  infinite->info() = -1;
  std::vector<FaceRef> around;
  around.reserve(3 * hull.size());
  for (const FaceRef& h : hull) {
    const Cell_handle c = h.cell;
    const int f = h.index;
    const bool even = f % 2 == 0;
    const Cell_handle inf = tds.create_cell(infinite, c->vertex(even ? (f + 2) % 4 : (f + 3) % 4),
                                            c->vertex((f + 1) % 4), c->vertex(even ? (f + 3) % 4 : (f + 2) % 4));
    if (infinite->cell() == Cell_handle()) infinite->set_cell(inf);
    tds.set_adjacency(c, f, inf, 0);
    for (int k = 1; k < 4; ++k) around.push_back(face_of(inf, k));
  }
  if (!pair_faces(dt, around).empty()) throw VolumeError("rub: the retained triangulation's hull is not closed");
  tds.set_dimension(3);
}

// CGAL's vertex removal orders the cells it creates by their vertices' addresses, which differ
// from run to run; the refinement visits cells in container order. So the triangulation is
// rebuilt from its tetrahedra in a canonical order (the same set of tetrahedra: the Delaunay
// triangulation is unique under CGAL's symbolic perturbation), which makes the mesh the same
// bit for bit on every run.
void relink_canonically(DT& dt, const Seeded& seeded) {
  std::vector<std::array<int, 4>> tets;
  tets.reserve(dt.number_of_finite_cells());
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    std::array<int, 4> t{c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info()};
    // Smallest id first by an even permutation (orientation kept).
    const int first = static_cast<int>(std::min_element(t.begin(), t.end()) - t.begin());
    static constexpr int kEven[4][4] = {{0, 1, 2, 3}, {1, 0, 3, 2}, {2, 3, 0, 1}, {3, 2, 1, 0}};
    std::array<int, 4> r{t[kEven[first][0]], t[kEven[first][1]], t[kEven[first][2]], t[kEven[first][3]]};
    // Then the smallest of the three cyclic rotations of the other three.
    while (!(r[1] < r[2] && r[1] < r[3])) r = {r[0], r[2], r[3], r[1]};
    tets.push_back(r);
  }
  std::sort(tets.begin(), tets.end());
  dt.clear();
  dt.tds().clear();
  dt.set_infinite_vertex(dt.tds().create_vertex());
  std::vector<Vertex_handle> vertex(seeded.points.size());
  for (std::size_t i = 0; i < vertex.size(); ++i) {
    vertex[i] = dt.tds().create_vertex();
    vertex[i]->set_point(to_point(seeded.points[i]));
    vertex[i]->info() = static_cast<int>(i);
  }
  link_cells(dt, vertex, tets);
  if (!dt.tds().is_valid()) throw VolumeError("rub: the triangulation with the outer boundary is not valid");
}

// kept_facets, with the cause said where it is the usual one: outer boundary points closer to
// the surface than its triangles' empty spheres reach, which an outer box at a small margin has.
std::vector<DT::Facet> kept_facets_near_outer(const DT& dt, const Domain& domain,
                                              const std::vector<Vertex_handle>& domain_vertex) {
  try {
    return kept_facets(dt, domain, domain_vertex, "rub", "the retained triangulation");
  } catch (const VolumeError& e) {
    const double needed = 2.0 * domain.info.surface_edge_mean;
    if (!(domain.info.min_clearance < needed)) throw;
    char hint[200];
    std::snprintf(hint, sizeof hint,
                  "; the outer boundary passes %.3g A from the surface, inside the surface triangles' "
                  "empty spheres: use a larger --margin (%.3g A or more) or another --backend",
                  domain.info.min_clearance, needed);
    throw VolumeError(e.what() + std::string(hint), e.offending_triangles());
  }
}

}  // namespace

void seed_from_retained(const Domain& domain, const surface::RubResult& rub, Seeded& seeded) {
  const surface::SampleDelaunay& retained = rub.delaunay;
  const std::size_t n_samples = rub.mesh.vertices.size();
  const std::size_t n_scaffold = retained.scaffold_points.size();
  const std::size_t n_retained = n_samples + n_scaffold + retained.far_points.size();
  if (retained.far_points.empty() || retained.tetrahedra.empty()) {
    throw VolumeError("rub: the surface mesh came without its retained Delaunay triangulation");
  }
  for (const auto& t : retained.tetrahedra) {
    for (int v : t) {
      if (v < 0 || static_cast<std::size_t>(v) >= n_retained) {
        throw VolumeError("rub: the retained triangulation names a vertex it does not have");
      }
    }
  }

  // Output ids: the domain's points first (surface vertices it keeps, outer points), then the
  // scaffold inside the outer boundary; far points, the rest of the scaffold and dropped surface
  // vertices leave.
  const std::size_t n_domain = domain.points.size();
  std::vector<int> output_id(n_retained, kDropped);
  for (std::size_t d = 0; d < domain.surface_points; ++d) output_id[domain.surface_vertex[d]] = static_cast<int>(d);
  seeded.points = domain.points;
  const double inradius = outer_inradius(domain);
  for (std::size_t k = 0; k < n_scaffold; ++k) {
    // The solvent lattice reaches past a small margin's outer boundary: such points would leave
    // tets outside the domain, so they leave with the far points.
    const Vec3& p = retained.scaffold_points[k];
    if (!strictly_inside_outer(domain, inradius, p)) continue;
    output_id[n_samples + k] = static_cast<int>(seeded.points.size());
    seeded.points.push_back(p);
  }
  seeded.fixed_points = n_domain;

  DT& dt = seeded.dt;
  dt.clear();
  dt.tds().clear();  // an empty data structure: not even the infinite vertex
  dt.set_infinite_vertex(dt.tds().create_vertex());
  std::vector<Vertex_handle> vertex(n_retained);
  for (std::size_t i = 0; i < n_retained; ++i) {
    const Vec3& p = i < n_samples ? rub.mesh.vertices[i]
                    : i < n_samples + n_scaffold ? retained.scaffold_points[i - n_samples]
                                                 : retained.far_points[i - n_samples - n_scaffold];
    vertex[i] = dt.tds().create_vertex();
    vertex[i]->set_point(to_point(p));
    vertex[i]->info() = static_cast<int>(i);
  }
  link_cells(dt, vertex, retained.tetrahedra);
  if (!dt.tds().is_valid()) throw VolumeError("rub: the retained triangulation is not a valid triangulation");
  for (std::size_t i = 0; i < n_retained; ++i) vertex[i]->info() = output_id[i];

  // The outer boundary, spatially sorted, each point located from the last.
  seeded.domain_vertex.assign(n_domain, Vertex_handle());
  for (std::size_t d = 0; d < domain.surface_points; ++d) seeded.domain_vertex[d] = vertex[domain.surface_vertex[d]];
  std::vector<std::size_t> order;
  for (std::size_t d = domain.surface_points; d < n_domain; ++d) order.push_back(d);
  std::vector<Point> points_of_domain;
  for (const Vec3& p : domain.points) points_of_domain.push_back(to_point(p));
  const std::vector<Point>& outer_points = points_of_domain;
  using SortTraits = CGAL::Spatial_sort_traits_adapter_3<K, CGAL::Pointer_property_map<Point>::const_type>;
  CGAL::spatial_sort(order.begin(), order.end(), SortTraits(CGAL::make_property_map(outer_points)));
  Cell_handle hint = dt.infinite_cell();
  for (std::size_t d : order) {
    const std::size_t before = dt.number_of_vertices();
    const Vertex_handle v = dt.insert(outer_points[d], hint);
    if (dt.number_of_vertices() != before + 1) throw VolumeError("rub: an outer boundary point coincides with another point");
    v->info() = static_cast<int>(d);
    seeded.domain_vertex[d] = v;
    hint = v->cell();
  }
  // Far points and dropped vertices out: the hull is now the outer boundary's.
  for (std::size_t i = 0; i < n_retained; ++i) {
    if (output_id[i] == kDropped) dt.remove(vertex[i]);
  }
  relink_canonically(dt, seeded);
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
    if (static_cast<std::size_t>(v->info()) < n_domain) seeded.domain_vertex[v->info()] = v;
  }

  // Every kept triangle must be a facet; its protecting ball is the smallest empty sphere through it.
  const auto circumcentre = dt.geom_traits().construct_circumcenter_3_object();
  const auto facets = kept_facets_near_outer(dt, domain, seeded.domain_vertex);
  seeded.protecting = protecting_balls_of(domain, facets, [&circumcentre](const Cell_handle& cell) {
    return to_vec(circumcentre(cell->vertex(0)->point(), cell->vertex(1)->point(), cell->vertex(2)->point(),
                               cell->vertex(3)->point()));
  });
  seeded.outer_inradius = inradius;
}

}  // namespace skinmesh::volume::detail::rub
