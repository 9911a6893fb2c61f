#include "cgal_skin.hpp"

namespace skinmesh::bench {

std::vector<CgalWeightedPoint> cgal_balls(const io::Molecule& molecule, double probe) {
  using CgalPoint = CgalWeightedPoint::Point;
  std::vector<CgalWeightedPoint> points;
  points.reserve(molecule.size());
  for (std::size_t i = 0; i < molecule.size(); ++i) {
    const double r = molecule.radii[i] + probe;
    if (r <= 0.0) continue;
    const auto& c = molecule.positions[i];
    points.emplace_back(CgalPoint(c[0], c[1], c[2]), 2.0 * r * r);
  }
  return points;
}

}  // namespace skinmesh::bench
