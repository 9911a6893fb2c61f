// The shape measures of one tetrahedron: the one place they are computed, for the reports and
// for the rub backend's refinement and improvement alike.
#pragma once

#include <array>

#include "skinmesh/volume/volume.hpp"

namespace skinmesh::volume::detail {

struct TetShape {
  double min_dihedral = 0.0, max_dihedral = 0.0;  // degrees
  double radius_edge = 0.0, radius_ratio = 0.0, volume = 0.0;
  std::array<double, 6> dihedral{};
};

// Dihedral angles, circumradius / shortest edge, 3 inradius / circumradius and signed volume
// (positive for a positively oriented tet) of the tet p[0..3].
TetShape tet_shape(const std::array<Vec3, 4>& p);

}  // namespace skinmesh::volume::detail
