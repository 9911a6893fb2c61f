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

struct SkinTopology {
  int b0 = 0, b1 = 0, b2 = 0;    // Betti numbers of the skin body
  int euler_characteristic = 0;  // of the body: b0 - b1 + b2
  std::vector<Shell> shells;     // b0 + b2 of them
  // Alpha complex (alpha = 0) simplex counts: vertices, edges, triangles, tetrahedra.
  std::array<std::size_t, 4> complex_counts{};
};

SkinTopology compute_topology(const SkinModel& skin);

}  // namespace skinmesh::surface
