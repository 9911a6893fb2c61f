// Topology of the skin body from the alpha complex (alpha = 0) of the regular triangulation:
// the body is homotopy equivalent to it, so components, tunnels and cavities are counted there.
#pragma once

#include <vector>

#include "skinmesh/surface/skin_model.hpp"

namespace skinmesh::surface {

// One connected component of the skin surface: the outer boundary of a body component, or
// the boundary of a cavity (a bounded component of the complement) inside it.
struct Shell {
  int body_component = -1;  // index of the body component it bounds
  bool cavity = false;      // true for the boundary of a bounded complement component
  int complement_component = -1;  // 0 is the unbounded outside; >0 cavities
  Vec3 seed;                // a point on this shell (f(seed) = 0 to rounding)
  CellId seed_cell = -1;    // mixed cell holding seed
};

// A probe of the skin: a point outside the body in complement component `complement` and a ball
// of the body next to that component; the segment from the point to the ball's centre crosses
// the skin. One per such (ball, complement) pair, so the probes are spread over every shell.
struct SurfaceProbe {
  Vec3 outside;
  int ball = -1;
  int complement = -1;
};

struct SkinTopology {
  int b0 = 0, b1 = 0, b2 = 0;    // Betti numbers of the skin body
  int euler_characteristic = 0;  // of the body: b0 - b1 + b2
  std::vector<Shell> shells;     // b0 + b2 of them
  // Alpha complex (alpha = 0) simplex counts: vertices, edges, triangles, tetrahedra.
  std::array<std::size_t, 4> complex_counts{};
  std::vector<SurfaceProbe> probes;
  std::vector<int> ball_component;  // body component of each ball; -1 for a ball not in K_0
};

SkinTopology compute_topology(const SkinModel& skin);

// A point on the skin, its mixed cell and the index of its shell in SkinTopology::shells.
struct ShellPoint {
  Vec3 point;
  CellId cell = -1;
  int shell = -1;
};

// Points on the skin where the probes whose ball centre lies in the box lo <= x < hi (each
// coordinate) first cross it, each with its shell: seeds for meshing one region of the skin.
// In probe order.
std::vector<ShellPoint> shell_points(const SkinModel& skin, const SkinTopology& topology, const Vec3& lo,
                                     const Vec3& hi);

}  // namespace skinmesh::surface
