// The rub backend: our own Delaunay refinement, seeded by the RUB mesher's retained Delaunay
// triangulation of its samples, followed by sliver removal. One file per operation:
//   rub_handoff.cpp  the retained triangulation as a CGAL triangulation, plus the outer boundary
//   rub_refine.cpp   Delaunay refinement (circumcentres), every RUB triangle's protecting ball kept empty
//   rub_improve.cpp  sliver removal: edge removal, 2-3 flips, smoothing, vertex insertion
//   rub_backend.cpp  the backend's runner, composing them
#pragma once

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <array>
#include <vector>

#include "backends.hpp"
#include "protecting_balls.hpp"

namespace skinmesh::volume::detail::rub {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
// Vertex info: the vertex's index in the backend's output points (domain points first), or
// kDropped for points that leave the triangulation (far points, vertices of filled cavities).
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K>;
// Cell info: a stamp, new for every cell the refinement creates, so a queued cell that was
// destroyed (and its memory reused) is recognised.
using Cb = CGAL::Triangulation_cell_base_with_info_3<unsigned, K, CGAL::Delaunay_triangulation_cell_base_3<K>>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using DT = CGAL::Delaunay_triangulation_3<K, Tds>;
using Point = K::Point_3;

constexpr int kDropped = -1;

inline Point to_point(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
inline Vec3 to_vec(const Point& p) { return {p.x(), p.y(), p.z()}; }

// The triangulation being refined and what the refinement must respect.
struct Seeded {
  DT dt;
  std::vector<Vec3> points;    // output points: the domain's first, then the scaffold's, then new ones
  std::size_t fixed_points = 0;  // points[0 .. fixed_points) are the domain's: never moved or removed
  std::vector<DT::Vertex_handle> domain_vertex;  // vertex of each domain point
  ProtectingBalls protecting;  // of every kept surface triangle
  double outer_inradius = 0.0;  // outer_inradius(domain)
};

// rub_handoff.cpp: the retained triangulation (samples, scaffold, far points) built as a CGAL
// triangulation without re-inserting a point, the outer boundary's points inserted, the far
// points and the vertices the domain drops removed; then every kept surface triangle is checked
// to be a facet and its protecting ball recorded. Throws VolumeError when the hand-off is
// inconsistent (a triangle missing, a retained triangulation that does not match the surface).
void seed_from_retained(const Domain& domain, const surface::RubResult& rub, Seeded& seeded);

struct RefineStats {
  std::size_t inserted = 0;            // circumcentres inserted
  std::size_t rejected_protected = 0;  // circumcentres inside a protecting ball (not inserted)
  std::size_t rejected_outside = 0;    // circumcentres outside the outer boundary (not inserted)
};

// rub_refine.cpp: Delaunay refinement by circumcentre insertion until every cell whose
// circumcentre may be inserted has radius-edge ratio <= params.radius_edge and circumradius <=
// the sizing field's (regular-tet) circumradius there. Points go in strictly inside the outer
// boundary and outside every protecting ball, so every domain triangle stays a Delaunay facet.
RefineStats refine(const Domain& domain, const VolumeParameters& params, Seeded& seeded);

struct ImproveStats {
  std::size_t edge_removals = 0, face_flips = 0, smoothings = 0, collapses = 0, insertions = 0;
  std::size_t passes = 0;
  std::size_t bad_before = 0, bad_after = 0;  // tets missing a target before and after
};

// rub_improve.cpp: removes slivers and other tets that miss the dihedral or radius-edge targets
// by edge removal (Shewchuk's optimal re-triangulation of the edge's ring), 2-3 flips, smoothing
// of free vertices, collapse of edges at a free vertex and vertex insertion, each accepted only when the worst tet it touches gets
// better. Kept surface triangles are never removed, split or moved; domain points never move.
// tets are positively oriented tetrahedra over points; new points are appended.
ImproveStats improve(const Domain& domain, const VolumeParameters& params, std::size_t fixed_points,
                     std::vector<Vec3>& points, std::vector<std::array<int, 4>>& tets);

}  // namespace skinmesh::volume::detail::rub
