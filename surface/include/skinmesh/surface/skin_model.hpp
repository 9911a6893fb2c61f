// SkinModel: the molecular skin surface F_B of a set of balls, evaluated exactly per mixed cell.
//
// Balls: atom i with van der Waals radius r_i gets the skin ball of radius sqrt(2)(r_i + probe)
// (weight w_i = R_i^2). The regular triangulation of the weighted centres (CGAL) gives the mixed
// complex mu_X = (1 - s) delta_X + s nu_X; inside mu_X the skin is the zero set of the quadric
//     f(x) = |u_perp|^2 - s/(1-s) |u_par|^2 - s w_X,      x - z_X = u_par + u_perp,
// which is the C^1 global function min over convex combinations b of (|x - z_b|^2 - s w_b).
// f < 0 inside the skin body. See ../shared/docs/skin-surface.md.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace skinmesh::surface {

using Vec3 = Eigen::Vector3d;

struct SkinParameters {
  double probe = 1.4;   // solvent probe radius added to each atom radius (Angstrom), >= 0
  double shrink = 0.5;  // shrink factor s, 0 < s < 1
};

// The precision bound on the input: every ball (centre coordinate plus skin ball radius R) must
// lie within kMaxExtentRatio times the smallest sphere-patch radius r_min = sqrt(s) R_min of the
// origin, in each of x, y and z. Doubles then resolve every position to 2e-10 r_min or better,
// which the skin's constructions and the mesher's tests need; beyond it (two atoms 1e7 A apart,
// coordinates of 1e10) the constructor refuses the input at once. For atoms of 1 A or more with
// the 1.4 A probe the bound is 2.4e6 A or more; PDB files cannot hold coordinates past 1e4 A.
constexpr double kMaxExtentRatio = 1e6;

// A mixed cell is identified by an index into SkinModel's arrays; its simplex has dim 0..3:
// 0 sphere patch (atom), 1 edge (hyperboloid neck), 2 triangle (hyperboloid), 3 tetrahedron (concave sphere).
using CellId = int;

class SkinModel {
 public:
  // Builds the regular triangulation and the mixed complex. centers and atom_radii are parallel.
  // Atoms of radius 0 with probe 0 have no ball and are dropped (counted in dropped_atoms()).
  // Throws std::invalid_argument on bad parameters, no balls, or balls beyond kMaxExtentRatio.
  SkinModel(const std::vector<Vec3>& centers, const std::vector<double>& atom_radii,
            const SkinParameters& params = {});
  ~SkinModel();
  SkinModel(SkinModel&&) noexcept;
  SkinModel& operator=(SkinModel&&) noexcept;

  const SkinParameters& parameters() const;
  std::size_t num_balls() const;           // balls given to the triangulation
  std::size_t dropped_atoms() const;       // atoms without a ball (radius 0, probe 0)
  std::size_t hidden_balls() const;        // balls redundant in the regular triangulation
  Vec3 ball_center(std::size_t i) const;   // i < num_balls()
  double ball_radius(std::size_t i) const; // skin ball radius sqrt(2)(r + probe)
  // For each atom given to the constructor: its ball index, or -1 when dropped.
  const std::vector<int>& atom_to_ball() const;

  // Mixed cells by simplex dimension (0..3).
  std::size_t num_cells(int dim) const;
  std::size_t num_cells() const;
  int cell_dimension(CellId c) const;
  // Ball indices of the cell's simplex (first cell_dimension(c)+1 entries valid, others -1).
  std::array<int, 4> cell_vertices(CellId c) const;
  Vec3 cell_focus(CellId c) const;   // z_X
  double cell_weight(CellId c) const;  // w_X

  // Mixed cell containing x, walking from hint (any cell id, or -1 to start from point location).
  CellId locate(const Vec3& x, CellId hint = -1) const;
  // True when x satisfies every facet inequality of cell c (within tol, in Angstrom).
  bool cell_contains(CellId c, const Vec3& x, double tol = 0.0) const;

  // The global function f (Angstrom^2); negative inside the skin body. cell: located if -1.
  double value(const Vec3& x, CellId cell = -1) const;
  bool inside(const Vec3& x, CellId cell = -1) const { return value(x, cell) < 0.0; }
  Vec3 gradient(const Vec3& x, CellId cell = -1) const;  // = 2 (x - p), p the centre of the touching ball
  Vec3 normal(const Vec3& x, CellId cell = -1) const;    // unit, points out of the body
  // Local length scale rho(x) = 1 / max |principal curvature| of the level set of f through x.
  double local_length_scale(const Vec3& x, CellId cell = -1) const;
  // Principal curvatures (k1 >= k2, signed: positive where the body is convex) at x.
  std::array<double, 2> principal_curvatures(const Vec3& x, CellId cell = -1) const;

  // All crossings of the segment a->b with the skin, as parameters t in [0, 1], ascending.
  // Found per mixed cell in closed form, hopping from cell to cell. hint: a cell near a.
  // cells, when given, gets the mixed cell of each crossing.
  std::vector<double> segment_intersections(const Vec3& a, const Vec3& b, CellId hint = -1,
                                            std::vector<CellId>* cells = nullptr) const;
  // The same into caller-owned buffers (cleared first): no allocation in a hot loop.
  void segment_intersections(const Vec3& a, const Vec3& b, CellId hint, std::vector<double>& roots,
                             std::vector<CellId>* cells) const;
  // First crossing of the ray a + t d (t >= 0, t <= t_max), or nullopt.
  std::optional<double> ray_intersection(const Vec3& a, const Vec3& d, double t_max,
                                         CellId hint = -1) const;
  // Projection of x onto the skin along the line x + t n(x) (n the normal of the level set at
  // x), the crossing nearest x; nullopt when the line meets the skin nowhere within max_distance.
  std::optional<Vec3> project(const Vec3& x, double max_distance, CellId* cell = nullptr) const;
  // Projection along a given direction (the crossing of the line x + t d nearest x).
  std::optional<Vec3> project_along(const Vec3& x, const Vec3& d, double max_distance,
                                    CellId* cell = nullptr) const;

  // Axis-aligned bounding box of the balls (skin ball radius), min and max corners.
  std::array<Vec3, 2> bounding_box() const;

  struct Impl;  // skin_model_impl.hpp, the library's own

 private:
  friend const Impl& model_impl(const SkinModel& model);
  std::unique_ptr<Impl> impl_;
};

}  // namespace skinmesh::surface
