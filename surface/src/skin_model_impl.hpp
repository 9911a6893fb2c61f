// Internal representation of SkinModel: the regular triangulation (CGAL) and the mixed complex as
// plain arrays indexed by CellId. Cells are ordered by simplex dimension, then by sorted ball
// indices, so ids do not depend on CGAL's internal iteration order.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Gmpq.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include "alpha_complex.hpp"
#include "skinmesh/grid/hash_grid.hpp"
#include "skinmesh/surface/skin_model.hpp"

namespace skinmesh::surface {

namespace cgal {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K, CGAL::Regular_triangulation_vertex_base_3<K>>;
using Cb = CGAL::Triangulation_cell_base_with_info_3<int, K, CGAL::Regular_triangulation_cell_base_3<K>>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using RT = CGAL::Regular_triangulation_3<K, Tds>;
using Weighted_point = RT::Weighted_point;
using Bare_point = RT::Bare_point;
}  // namespace cgal

// Exact rational arithmetic for the constructions that floating point cannot carry: the focus
// of a nearly flat simplex (its power centre runs off to 1e16 A, or to garbage when solved in
// doubles) and the normal of a facet whose two centres are nearly aligned with the simplex.
namespace exact {
using Q = CGAL::Gmpq;
struct QVec {
  Q x, y, z;
};
inline QVec qv(const Vec3& v) { return {Q(v.x()), Q(v.y()), Q(v.z())}; }
inline QVec sub(const QVec& a, const QVec& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline QVec scaled(const Q& t, const QVec& a) { return {t * a.x, t * a.y, t * a.z}; }
inline QVec add(const QVec& a, const QVec& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Q dot(const QVec& a, const QVec& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline QVec cross(const QVec& a, const QVec& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline Vec3 to_vec(const QVec& a) { return Vec3(CGAL::to_double(a.x), CGAL::to_double(a.y), CGAL::to_double(a.z)); }
// Focus offset y = z_X - c_a (a = v[0]) and weight w_X = w_a - |y|^2 of the simplex with sorted
// ball indices v and dimension k (1..3), exactly. The simplex must be non-degenerate (CGAL's
// exact predicates guarantee that for every simplex of the regular triangulation).
void focus(const std::vector<Vec3>& centers, const std::vector<double>& weights, const std::array<int, 4>& v, int k,
           QVec& y, Q& wx);
}  // namespace exact

// One facet of a mixed cell: the boundary between mu_X (lower) and mu_Y = mu_{X + v} (upper).
// h(x) = normal . x - offset is > 0 on the upper side; normal is unit (or zero when degenerate).
struct FacetPlane {
  Vec3 normal;
  double offset;
};

// Largest condition number (estimate) a double construction may have before it is done exactly.
constexpr double kMaxCondition = 1e6;

struct SkinModel::Impl {
  SkinParameters params;
  double c_par = 1.0;  // s / (1 - s), the weight of |u_par|^2 in f

  // Balls (only atoms that have one).
  std::vector<Vec3> centers;
  std::vector<double> weights;  // w = R^2
  std::vector<int> atom_to_ball;
  std::size_t dropped = 0;
  std::size_t hidden = 0;

  // K_0 of the balls, for the topology (built alongside the arrays below).
  AlphaComplex alpha;
  // The balls that are vertices of the complex, by centre: where a walk without a hint starts.
  grid::HashGrid ball_grid;
  Vec3 ball_lo = Vec3::Zero(), ball_hi = Vec3::Zero();  // their centres' bounding box
  double max_weight = 0;

  // Mixed complex, one entry per simplex of the regular triangulation (finite ones).
  std::array<CellId, 5> dim_begin{};            // cells of dim k are [dim_begin[k], dim_begin[k+1])
  std::vector<std::array<int, 4>> verts;        // sorted ball indices, -1 padded
  std::vector<Vec3> focus;                      // z_X
  std::vector<double> weight;                   // w_X
  std::vector<Vec3> axis;                       // dim 1: unit edge direction; dim 2: unit normal
  std::vector<std::array<CellId, 4>> down;      // down[c][i]: face omitting verts[c][i] (dim >= 1)
  std::vector<int> up_begin;                    // CSR of cofaces: up_cell[up_begin[c] .. up_begin[c+1])
  std::vector<CellId> up_cell;
  std::vector<int> up_vertex;                   // the ball the coface adds
  std::vector<CellId> ball_cell;                // ball -> its vertex cell, -1 when hidden
  // The facet of each (face, coface) pair, indexed like up_cell: one plane seen from both of its
  // cells, so the two sides agree bit for bit and the walk is consistent (about 80 pairs a
  // ball). Its offset is stored for every pair, its normal only for an edge-triangle pair: a
  // vertex-edge pair's normal is the edge's direction and a triangle-tetrahedron pair's is the
  // triangle's axis or its negation (tri_pair_flipped), recomputed by pair_plane as
  // facet_plane computes them (12 bytes a pair instead of 32 for most).
  std::vector<double> plane_offset;
  std::vector<Vec3> edge_pair_normal;            // pairs from up_begin[dim_begin[1]] to up_begin[dim_begin[2]]
  std::vector<unsigned char> tri_pair_flipped;   // pairs from up_begin[dim_begin[2]] to up_begin[dim_begin[3]]
  std::vector<std::array<int, 4>> down_pair;    // down_pair[c][i]: the pair (down[c][i], c), -1 padded

  int dim(CellId c) const {
    int k = 0;
    while (c >= dim_begin[k + 1]) ++k;
    return k;
  }
  // Projection of v onto lin(delta_X).
  Vec3 par(CellId c, int k, const Vec3& v) const {
    switch (k) {
      case 0: return Vec3::Zero();
      case 1: return axis[c].dot(v) * axis[c];
      case 2: return v - axis[c].dot(v) * axis[c];
      default: return v;
    }
  }
  // The plane between lower cell x and upper cell y = x + ball v.
  FacetPlane facet_plane(CellId x, CellId y, int v) const;
  // The same for pair j (lower cell x, added ball v), from the stored parts.
  FacetPlane pair_plane(int j, CellId x, int v) const;
  // The mixed complex's arrays (verts to down_pair) and the ball grid, from the balls.
  void build_complex();
  void build_facets();

  // Locate by walking; see skin_locate.cpp. start_cell: the vertex cell of the ball nearest x
  // in power distance |x - c|^2 - w.
  void build_ball_grid();
  CellId start_cell(const Vec3& x) const;
  CellId walk(const Vec3& x, CellId start) const;
  // Signed distances to every facet of c: > 0 means violated; calls visit(neighbor, distance).
  template <class Visit>
  void for_each_facet(CellId c, const Vec3& x, Visit&& visit) const;

  double value_in(CellId c, const Vec3& x) const;
  Vec3 gradient_in(CellId c, const Vec3& x) const;
};

// The facets below c (its faces, by ascending id) and then above it (its cofaces); side * h(x) > 0
// means x lies beyond the facet, in the neighbour.
template <class Visit>
void SkinModel::Impl::for_each_facet(CellId c, const Vec3& x, Visit&& visit) const {
  (void)x;
  // A vertex cell has no faces (its down entries are -1); face i of a k-cell omits vertex i.
  if (c >= dim_begin[1])
    for (int i = dim(c); i >= 0; --i) visit(down[c][i], pair_plane(down_pair[c][i], down[c][i], verts[c][i]), -1.0);
  for (int j = up_begin[c]; j < up_begin[c + 1]; ++j) visit(up_cell[j], pair_plane(j, c, up_vertex[j]), +1.0);
}

inline FacetPlane SkinModel::Impl::pair_plane(int j, CellId x, int v) const {
  Vec3 n;
  if (x < dim_begin[1]) {
    n = centers[v] - centers[verts[x][0]];
  } else if (x < dim_begin[2]) {
    return {edge_pair_normal[j - up_begin[dim_begin[1]]], plane_offset[j]};
  } else {
    n = tri_pair_flipped[j - up_begin[dim_begin[2]]] ? Vec3(-axis[x]) : axis[x];
  }
  const double nn = n.norm();
  return {nn > 0.0 ? Vec3(n / nn) : Vec3::Zero(), plane_offset[j]};
}

// The implementation behind a model, for the library's algorithms (topology.cpp).
inline const SkinModel::Impl& model_impl(const SkinModel& model) { return *model.impl_; }

}  // namespace skinmesh::surface
