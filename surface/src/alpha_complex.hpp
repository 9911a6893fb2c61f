// The alpha complex K_0 (alpha = 0) of the balls, decided exactly by CGAL's Fixed_alpha_shape_3:
// what the topology needs of it. It needs the balls alone, so the skin model builds it in
// parallel with its own arrays (a regular triangulation of its own: each pass over a
// triangulation is serial, and the two run side by side).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "disjoint_sets.hpp"

#include "skinmesh/surface/skin_model.hpp"

namespace skinmesh::surface {

// Dense labels 0..count-1 for the sets of the active items, in order of their first item
// (whichever item is a set's root); -1 for the others.
std::vector<int> label_roots(DisjointSets& sets, const std::vector<bool>& active, int& count);

// A point outside the body, in complement component `complement`, and a ball of K_0 next to
// that component: the segment from the point to the ball's centre crosses the shell between.
struct AlphaProbe {
  Vec3 outside;
  int ball = -1;
  int complement = -1;
  // >= 0: the probe starts at the orthocentre of AlphaComplex::tetrahedra[tetrahedron], the
  // model's focus of it (exact for a sliver), and `outside` is not set.
  int tetrahedron = -1;
  bool first_of_ball = false;  // the first probe of its (ball, complement) pair
  bool shell_seed = false;     // among the first 32 probes of its (complement, body component)
};

struct AlphaComplex {
  // The balls' regular triangulation has dimension < 3: nothing below is set, and K_0 is decided
  // from the model's arrays (exact rationals).
  bool flat = false;
  std::array<std::size_t, 4> counts{};  // simplices of K_0 by dimension
  std::vector<int> ball_component;      // body component of each ball; -1 when not a vertex of K_0
  int body_components = 0;
  int complement_components = 1;        // 0 is the unbounded outside
  // The probes that are first of their (ball, complement) pair or shell seeds, in CGAL's cell
  // order; one per vertex of each exterior cell before that choice.
  std::vector<AlphaProbe> probes;
  // Sorted ball indices of the exterior tetrahedra the probes name.
  std::vector<std::array<int, 4>> tetrahedra;
};

// K_0 of the balls (centres, weights = squared radii), with its probes; dimension 3 or flat.
AlphaComplex alpha_complex(const std::vector<Vec3>& centres, const std::vector<double>& weights);

// A probe from an exterior cell into the ball at one of its corners, before the choice of those
// kept; cell >= 0 names the exterior tetrahedron whose orthocentre it starts from.
struct RawProbe {
  Vec3 outside;
  int ball = -1;
  int complement = -1;
  int cell = -1;
};

// The probes whose ball is in K_0 (ball_component >= 0) and that are the first of their (ball,
// complement) pair or among the first 32 of their (complement, body component), in order; their
// tetrahedron is the raw probe's cell.
std::vector<AlphaProbe> select_probes(const std::vector<RawProbe>& raw, const std::vector<int>& ball_component);

}  // namespace skinmesh::surface
