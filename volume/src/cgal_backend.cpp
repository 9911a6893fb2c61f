// CGAL Mesh_3 backend, keeping the RUB surface exactly.
//
// Why no stock domain: Mesh_3 decides which facets form the surface by intersecting each
// facet's dual Voronoi segment with the domain's surface, and splits surface facets that are
// bad or encroached. Polyhedral_mesh_domain_3 over the RUB mesh therefore re-meshes the
// surface (its restricted Delaunay facets are not the RUB triangles wherever those are not
// Gabriel), and protecting every RUB edge as a feature (Polyhedral_mesh_domain_with_features_3)
// covers every edge with protecting balls and puts new points on them. Protecting the
// vertices with weighted points instead was tried: the weights that make Mesh_3 leave
// the facets alone change the weighted Delaunay triangulation enough to lose RUB triangles and
// to leave badly shaped tets unrefined. So the RUB surface is protected this way:
//  1. The initial triangulation is the Delaunay triangulation of the RUB vertices and the
//     outer boundary's vertices. The RUB triangles are restricted Delaunay triangles of their
//     vertices and the outer points are far away, so they are facets of it (checked).
//  2. For each RUB triangle the smallest empty sphere through its vertices is recorded. As
//     long as no point is ever inserted inside it, the sphere stays empty and the triangle
//     stays a Delaunay facet. Refinement runs with a cell criterion (ProtectedCellCriteria)
//     that calls a cell bad only when the point Mesh_3 would insert for it (its circumcentre)
//     lies in none of these spheres and inside the outer boundary; a cell that could only be
//     improved by breaking the surface stays as it is (the trade TetGen's -Y makes). During
//     refinement the domain reports no RUB surface facets, so Mesh_3 never tries to split one.
//  3. For the optimizers (ODT, Lloyd, perturb, exude) the domain switches to recognizing the
//     RUB triangles exactly: a dual segment whose ends both lie on the line through a RUB
//     triangle's circumcentre along its normal is that triangle's dual; every dual ray is a
//     convex-hull facet, i.e. the outer boundary. Mesh_3 reverts any vertex move that changes
//     the surface facets, exude stops before flipping one, and the boundary vertices have
//     dimension 1 so no optimizer moves or pumps them.
// The outer boundary is the convex hull of its points: during refinement the criterion only
// inserts points strictly inside it, so it never changes; for the optimizers its facets are
// surface facets too (recognized from their dual rays).
// Region ids are not taken from Mesh_3: the stage flood-fills them between the kept triangles
// (finish_mesh.cpp), which is exact once every RUB triangle is a face.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_edge_criteria_3.h>
#include <CGAL/Mesh_facet_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/exude_mesh_3.h>
#include <CGAL/lloyd_optimize_mesh_3.h>
#include <CGAL/odt_optimize_mesh_3.h>
#include <CGAL/perturb_mesh_3.h>
#include <CGAL/refine_mesh_3.h>
#include <CGAL/spatial_sort.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>

#include "backends.hpp"
#include "protecting_balls.hpp"

namespace skinmesh::volume::detail {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

// Size of the little triangle around each RUB circumcentre that dual lines are looked up
// with, relative to the circumradius: large against rounding, small against the mesh.
constexpr double kProxySize = 0.05;
// A segment is a triangle's dual when both its ends lie this close (A) to the dual line.
constexpr double kDualTolerance = 1e-7;

Point to_point(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
Vec3 to_vec(const Point& p) { return {p.x(), p.y(), p.z()}; }

// Surface patch ids: (region behind, region in front), as a labeled domain names them.
using Patch = std::pair<int, int>;
const Patch kOuterPatch(kRegionSolvent, 0);

struct DualLine {
  Vec3 centre;    // circumcentre of the triangle
  Vec3 normal;    // unit
  double radius;  // circumradius
  Patch patch;
};

// The Mesh_3 domain. Index types, Is_in_domain (every point in subdomain 1) and the bounding
// box come from a labeled domain; the surface queries are replaced (see the file comment).
class ExactSurfaceDomain : public CGAL::Labeled_mesh_domain_3<Kernel> {
 public:
  using Base = CGAL::Labeled_mesh_domain_3<Kernel>;

  ExactSurfaceDomain(const CGAL::Bbox_3& bbox, std::vector<DualLine> duals,
                     std::vector<Vec3> outer_points)
      : Base(Base::Fct([](const Point&) { return 1; }), bbox),
        duals_(std::move(duals)),
        outer_points_(std::move(outer_points)) {
    proxies_.reserve(duals_.size());
    for (const DualLine& d : duals_) {
      const Vec3 axis = std::abs(d.normal.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
      const Vec3 u = d.normal.cross(axis).normalized() * (kProxySize * d.radius);
      const Vec3 v = d.normal.cross(u);
      proxies_.emplace_back(to_point(d.centre + u), to_point(d.centre - 0.5 * u + 0.866 * v),
                            to_point(d.centre - 0.5 * u - 0.866 * v));
    }
    tree_.insert(proxies_.cbegin(), proxies_.cend());
    tree_.build();
  }

  // Refinement: RUB triangles are not surface facets (ProtectedCellCriteria keeps them).
  // Optimization: they are, so Mesh_3 refuses moves that would change them.
  void recognize_surface(bool on) { recognize_surface_ = on; }

  struct Do_intersect_surface {
    const ExactSurfaceDomain* domain;
    Surface_patch operator()(const Segment_3& s) const { return domain->match(s.source(), s.target()); }
    Surface_patch operator()(const Ray_3&) const {
      return domain->recognize_surface_ ? Surface_patch(kOuterPatch) : Surface_patch();
    }
    Surface_patch operator()(const Line_3& l) const { return domain->match(l.point(0), l.point(1)); }
  };
  Do_intersect_surface do_intersect_surface_object() const { return {this}; }

  struct Construct_intersection {
    const ExactSurfaceDomain* domain;
    Intersection operator()(const Segment_3& s) const { return domain->intersect(s.source(), s.target()); }
    Intersection operator()(const Ray_3& r) const { return domain->intersect_outer(r); }
    Intersection operator()(const Line_3& l) const { return domain->intersect(l.point(0), l.point(1)); }
  };
  Construct_intersection construct_intersection_object() const { return {this}; }

 private:
  using ProxyTriangle = Kernel::Triangle_3;
  using ProxyPrimitive =
      CGAL::AABB_triangle_primitive<Kernel, std::vector<ProxyTriangle>::const_iterator>;
  using ProxyTree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, ProxyPrimitive>>;

  // The RUB triangle whose dual line carries segment ab, or -1.
  int find_dual(const Point& a, const Point& b) const {
    if (!recognize_surface_ || a == b) return -1;
    std::vector<ProxyTree::Primitive_id> hits;
    tree_.all_intersected_primitives(Line_3(a, b), std::back_inserter(hits));
    const Vec3 pa = to_vec(a), pb = to_vec(b);
    for (const auto& hit : hits) {
      const auto index = static_cast<std::size_t>(hit - proxies_.cbegin());
      const DualLine& d = duals_[index];
      auto off_line = [&d](const Vec3& p) {
        const Vec3 r = p - d.centre;
        return (r - r.dot(d.normal) * d.normal).norm();
      };
      if (off_line(pa) < kDualTolerance && off_line(pb) < kDualTolerance) return static_cast<int>(index);
    }
    return -1;
  }

  Surface_patch match(const Point& a, const Point& b) const {
    const int t = find_dual(a, b);
    if (t < 0) return Surface_patch();
    return duals_[t].patch;
  }

  // The surface centre: the segment's point nearest the circumcentre, so the ball Mesh_3
  // tests encroachment with is the smallest empty one through the triangle.
  Intersection intersect(const Point& a, const Point& b) const {
    const int t = find_dual(a, b);
    if (t < 0) return Intersection(Point(0, 0, 0), Index(), 0);
    const Vec3 pa = to_vec(a), ab = to_vec(b) - pa;
    const double s = std::clamp((duals_[t].centre - pa).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return Intersection(to_point(pa + s * ab), Index(duals_[t].patch), 2);
  }

  // Mesh_3 (CGAL_MESH_3_NO_LONGER_CALLS_DO_INTERSECT_3) asks Construct_intersection only;
  // dimension 0 in the answer means "no intersection".
  // A dual ray belongs to a convex-hull facet, whose outward normal is the ray's direction;
  // its plane is the supporting plane of the outer points in that direction.
  Intersection intersect_outer(const Ray_3& ray) const {
    if (!recognize_surface_) return Intersection(Point(0, 0, 0), Index(), 0);
    const Vec3 source = to_vec(ray.source());
    const Vec3 d = to_vec(CGAL::ORIGIN + ray.to_vector()).normalized();
    double support = -std::numeric_limits<double>::infinity();
    for (const Vec3& p : outer_points_) support = std::max(support, p.dot(d));
    const double step = std::max(0.0, support - source.dot(d));
    return Intersection(to_point(source + step * d), Index(kOuterPatch), 2);
  }

  std::vector<DualLine> duals_;
  std::vector<Vec3> outer_points_;
  std::vector<ProxyTriangle> proxies_;
  ProxyTree tree_;
  bool recognize_surface_ = false;
};

using Tr = CGAL::Mesh_triangulation_3<ExactSurfaceDomain, CGAL::Default, CGAL::Sequential_tag>::type;
using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr>;
using WeightedPoint = Tr::Weighted_point;
using VertexHandle = Tr::Vertex_handle;
using CellHandle = Tr::Cell_handle;

// The refinement's cell criterion: radius-edge ratio and size as usual, measured on the
// tet's own (unweighted) circumsphere, but a cell counts as bad only when the point Mesh_3
// would insert for it is safe (file comment, step 2).
class ProtectedCellCriteria {
 public:
  using Cell_quality = std::pair<int, double>;  // (criterion, quality); smaller is worse
  using Is_cell_bad = boost::optional<Cell_quality>;

  ProtectedCellCriteria(double radius_edge, const SizingField* sizing,
                        const ProtectingBalls* forbidden, const Domain* domain, double inner_radius)
      : radius_edge_(radius_edge),
        sizing_(sizing),
        forbidden_(forbidden),
        domain_(domain),
        inner_radius_(inner_radius) {}

  Is_cell_bad operator()(const Tr& tr, const CellHandle& cell) const {
    std::array<Vec3, 4> p;
    for (int i = 0; i < 4; ++i) p[i] = to_vec(tr.point(cell, i).point());
    const Vec3 e1 = p[1] - p[0], e2 = p[2] - p[0], e3 = p[3] - p[0];
    const double det = e1.dot(e2.cross(e3));
    if (det == 0.0) return Is_cell_bad();
    const double radius = (e1.squaredNorm() * e2.cross(e3) + e2.squaredNorm() * e3.cross(e1) +
                           e3.squaredNorm() * e1.cross(e2)).norm() / (2.0 * std::abs(det));
    double shortest = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 4; ++a) {
      for (int b = a + 1; b < 4; ++b) shortest = std::min(shortest, (p[a] - p[b]).squaredNorm());
    }
    shortest = std::sqrt(shortest);

    const Vec3 target = to_vec(cell->weighted_circumcenter(tr.geom_traits()));
    const double ratio = radius / shortest;
    Is_cell_bad bad;
    if (ratio > radius_edge_) {
      bad = Cell_quality(0, (radius_edge_ / ratio) * (radius_edge_ / ratio));
    } else if (radius > kCircumradiusPerEdge * sizing_->smallest()) {
      // (Below the smallest size anywhere no cell is too big: skip the field's lookup, the
      // costly part of this test, for the many small cells near the surface.)
      const double bound = kCircumradiusPerEdge * (*sizing_)(target);
      if (radius > bound) bad = Cell_quality(1, (bound / radius) * (bound / radius));
    }
    if (!bad || !inside_outer(target) || forbidden_->contains(target)) return Is_cell_bad();
    return bad;
  }

 private:
  bool inside_outer(const Vec3& x) const { return strictly_inside_outer(*domain_, inner_radius_, x); }

  double radius_edge_;
  const SizingField* sizing_;
  const ProtectingBalls* forbidden_;
  const Domain* domain_;
  double inner_radius_;
};

using Criteria = CGAL::Mesh_criteria_3<Tr, CGAL::Mesh_edge_criteria_3<Tr>,
                                       CGAL::Mesh_facet_criteria_3<Tr>, ProtectedCellCriteria>;

std::vector<WeightedPoint> weighted_points(const Domain& domain) {
  std::vector<WeightedPoint> wp;
  wp.reserve(domain.points.size());
  for (const Vec3& p : domain.points) wp.emplace_back(to_point(p), 0.0);
  return wp;
}

// Inserts the points (spatially sorted, each located from the last) and returns their
// vertices; throws when some were merged or hidden.
std::vector<VertexHandle> insert_points(Tr& tr, const std::vector<WeightedPoint>& wp) {
  std::vector<std::size_t> order(wp.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::vector<Point> bare;
  bare.reserve(wp.size());
  for (const WeightedPoint& p : wp) bare.push_back(p.point());
  const std::vector<Point>& sort_by = bare;
  using SortTraits =
      CGAL::Spatial_sort_traits_adapter_3<Kernel, CGAL::Pointer_property_map<Point>::const_type>;
  CGAL::spatial_sort(order.begin(), order.end(), SortTraits(CGAL::make_property_map(sort_by)));
  std::vector<VertexHandle> vertex(wp.size());
  CellHandle hint;
  for (std::size_t i : order) {
    vertex[i] = tr.insert(wp[i], hint);
    if (vertex[i] != VertexHandle()) hint = vertex[i]->cell();
  }
  if (tr.number_of_vertices() != wp.size()) {
    throw VolumeError("cgal: " + std::to_string(wp.size() - tr.number_of_vertices()) +
                      " domain points were merged or hidden in the initial triangulation");
  }
  return vertex;
}

// The facet of each kept surface triangle; throws when some are not facets. Before refinement
// the surface is not Delaunay there (it always is for a RUB mesh); after it, the protection
// failed. Either way the surface would not be kept.
std::vector<Tr::Facet> surface_facets(const Tr& tr, const Domain& domain, const std::vector<VertexHandle>& vertex) {
  return kept_facets(tr, domain, vertex, "cgal", "the Delaunay triangulation");
}

// For each RUB triangle, the smallest empty sphere through its vertices: centred at the point
// of its dual segment nearest its circumcentre.
ProtectingBalls forbidden_balls(const Tr& tr, const Domain& domain, const std::vector<Tr::Facet>& facets) {
  return protecting_balls_of(domain, facets,
                             [&tr](const CellHandle& c) { return to_vec(c->weighted_circumcenter(tr.geom_traits())); });
}

// The RUB triangles and the convex hull's facets as the complex's surface, for the optimizers.
void put_boundary_in_complex(C3t3& c3t3, const Domain& domain, const std::vector<VertexHandle>& vertex) {
  Tr& tr = c3t3.triangulation();
  std::vector<Tr::Facet> in_complex(c3t3.facets_in_complex_begin(), c3t3.facets_in_complex_end());
  for (const Tr::Facet& f : in_complex) c3t3.remove_from_complex(f);
  const std::vector<Tr::Facet> facets = surface_facets(tr, domain, vertex);
  for (std::size_t t = 0; t < facets.size(); ++t) {
    c3t3.add_to_complex(facets[t], Patch(domain.back_region[t], domain.front_region[t]));
  }
  std::vector<CellHandle> hull;
  tr.incident_cells(tr.infinite_vertex(), std::back_inserter(hull));
  for (const CellHandle& c : hull) c3t3.add_to_complex(Tr::Facet(c, c->index(tr.infinite_vertex())), kOuterPatch);
}

RawMesh extract(const C3t3& c3t3, const Domain& domain, const std::vector<VertexHandle>& vertex) {
  const Tr& tr = c3t3.triangulation();
  RawMesh mesh;
  mesh.points = domain.points;
  std::unordered_map<const void*, int> index_of;
  for (std::size_t i = 0; i < vertex.size(); ++i) index_of[&*vertex[i]] = static_cast<int>(i);
  for (auto v = tr.finite_vertices_begin(); v != tr.finite_vertices_end(); ++v) {
    if (index_of.count(&*v) > 0) continue;
    index_of[&*v] = static_cast<int>(mesh.points.size());
    mesh.points.push_back(to_vec(v->point().point()));
  }
  for (auto c = tr.finite_cells_begin(); c != tr.finite_cells_end(); ++c) {
    mesh.tets.push_back({index_of.at(&*c->vertex(0)), index_of.at(&*c->vertex(1)),
                         index_of.at(&*c->vertex(2)), index_of.at(&*c->vertex(3))});
  }
  return mesh;
}

void ignore_warning(const char*, const char*, const char*, int, const char*) {}

// Mesh_3 warns that refinement "can't start" when the complex has no surface facets; here it
// can (cells are refined) and has none on purpose, so CGAL's warnings are silenced meanwhile.
class QuietWarnings {
 public:
  QuietWarnings() : previous_(CGAL::set_warning_handler(ignore_warning)) {}
  ~QuietWarnings() { CGAL::set_warning_handler(previous_); }
  QuietWarnings(const QuietWarnings&) = delete;
  QuietWarnings& operator=(const QuietWarnings&) = delete;

 private:
  CGAL::Failure_function previous_;
};

}  // namespace

RawMesh run_cgal(const Domain& domain, const surface::RubResult&, const VolumeParameters& params) {
  std::vector<std::pair<std::string, double>> phases;
  auto start = std::chrono::steady_clock::now();
  auto phase_done = [&phases, &start](const char* name) {
    phases.emplace_back(name, seconds_since(start));
    start = std::chrono::steady_clock::now();
  };
  C3t3 c3t3;
  Tr& tr = c3t3.triangulation();
  const std::vector<WeightedPoint> wp = weighted_points(domain);
  const std::vector<VertexHandle> vertex = insert_points(tr, wp);
  const std::vector<Tr::Facet> facets = surface_facets(tr, domain, vertex);
  const ProtectingBalls forbidden = forbidden_balls(tr, domain, facets);
  std::vector<DualLine> duals;
  for (std::size_t t = 0; t < domain.outer_first; ++t) {
    const auto& tri = domain.triangles[t];
    const Vec3& a = domain.points[tri[0]];
    const Vec3& b = domain.points[tri[1]];
    const Vec3& c = domain.points[tri[2]];
    duals.push_back({triangle_circumcentre(a, b, c), (b - a).cross(c - a).normalized(),
                     triangle_circumradius(a, b, c), Patch(domain.back_region[t], domain.front_region[t])});
  }
  CGAL::Bbox_3 bbox;
  for (const Vec3& p : domain.points) bbox += to_point(p).bbox();
  ExactSurfaceDomain mesh_domain(bbox, std::move(duals),
                                 std::vector<Vec3>(domain.points.begin() + static_cast<long>(domain.surface_points),
                                                   domain.points.end()));

  // Initial complex: every finite cell in subdomain 1, no surface facets (see the file
  // comment), every domain vertex fixed (dimension 1).
  for (auto c = tr.finite_cells_begin(); c != tr.finite_cells_end(); ++c) c3t3.add_to_complex(c, 1);
  for (const VertexHandle& v : vertex) {
    c3t3.set_dimension(v, 1);
    c3t3.set_index(v, ExactSurfaceDomain::Index(kOuterPatch));
  }

  const double inner_radius = outer_inradius(domain);

  phase_done("initial triangulation");

  const ProtectedCellCriteria cell_criteria(params.radius_edge, domain.sizing.get(), &forbidden, &domain,
                                            inner_radius);
  const Criteria criteria(CGAL::Mesh_edge_criteria_3<Tr>(0.0),
                          CGAL::Mesh_facet_criteria_3<Tr>(0.0, 0.0, 0.0), cell_criteria);
  mesh_domain.recognize_surface(false);
  {
    const QuietWarnings quiet;
    CGAL::refine_mesh_3(c3t3, mesh_domain, criteria, CGAL::parameters::no_perturb(),
                        CGAL::parameters::no_exude(), CGAL::parameters::no_reset_c3t3());
  }
  phase_done("refine");

  // Optimization: the surface facets in the complex, recognized by the domain.
  mesh_domain.recognize_surface(true);
  put_boundary_in_complex(c3t3, domain, vertex);
  std::string settings = "CGAL Mesh_3 refine (radius-edge " + format_number(params.radius_edge) +
                         ", circumradius 0.612 h(x), surface protected)";
  const double limit = params.cgal_optimizer_seconds;
  const double sliver_bound = params.min_dihedral;
  if (params.cgal_odt) {
    CGAL::odt_optimize_mesh_3(c3t3, mesh_domain, CGAL::parameters::time_limit = limit);
    settings += ", odt";
    phase_done("odt");
  }
  if (params.cgal_lloyd) {
    CGAL::lloyd_optimize_mesh_3(c3t3, mesh_domain, CGAL::parameters::time_limit = limit);
    settings += ", lloyd";
    phase_done("lloyd");
  }
  if (params.cgal_perturb) {
    CGAL::perturb_mesh_3(c3t3, mesh_domain, CGAL::parameters::time_limit = limit,
                         CGAL::parameters::sliver_bound = sliver_bound);
    settings += ", perturb (" + format_number(sliver_bound) + " deg)";
    phase_done("perturb");
  }
  if (params.cgal_exude) {
    // exude_mesh_3 pumps surface vertices too (Slivers_exuder::pump_vertices<true>) and then
    // re-triangulates the surface around them, which would change the RUB triangles. It only
    // pumps vertices of cells in the complex, so the cells touching the boundary are taken
    // out of it: boundary vertices are never pumped, and a pumped interior vertex still stops
    // before flipping a surface facet (those stay in the complex).
    std::vector<CellHandle> boundary_cells;
    for (auto c = tr.finite_cells_begin(); c != tr.finite_cells_end(); ++c) {
      for (int i = 0; i < 4; ++i) {
        if (c3t3.in_dimension(c->vertex(i)) < 2) {
          boundary_cells.push_back(c);
          break;
        }
      }
    }
    for (const CellHandle& c : boundary_cells) c3t3.remove_from_complex(c);
    CGAL::exude_mesh_3(c3t3, CGAL::parameters::time_limit = limit,
                       CGAL::parameters::sliver_bound = sliver_bound);
    settings += ", exude (" + format_number(sliver_bound) + " deg)";
    phase_done("exude");
  }
  RawMesh mesh = extract(c3t3, domain, vertex);
  mesh.settings = settings;
  mesh.phases = std::move(phases);
  if (params.allow_surface_steiner) {
    mesh.warnings.push_back("the cgal backend always keeps the surface; allow_surface_steiner is ignored");
  }
  return mesh;
}

}  // namespace skinmesh::volume::detail
