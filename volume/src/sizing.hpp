// The grading: target edge length h(x) = min over surface vertices v of
// (h_v + grading |x - v|), capped by the edge of a max-volume tet. h_v is the surface mesh's
// own edge length at v, so tets next to the surface match its triangles, and the field grows
// with slope `grading` away from the surface on both sides (into the molecule too). The min
// is taken over the few nearest vertices, which is the same wherever h_v varies slowly along
// the surface, as it does on a RUB mesh.
#pragma once

#include <memory>
#include <vector>

#include "skinmesh/volume/volume.hpp"

namespace skinmesh::volume::detail {

// A regular tet of edge h has circumradius sqrt(6)/4 h: the circumradius bound a refinement
// derives from the field, so every backend is asked for the same edge lengths.
constexpr double kCircumradiusPerEdge = 0.6123724356957945;

class SizingField {
 public:
  // max_edge <= 0: no cap.
  SizingField(std::vector<Vec3> surface_points, std::vector<double> surface_size, double grading,
              double max_edge);
  ~SizingField();
  SizingField(const SizingField&) = delete;
  SizingField& operator=(const SizingField&) = delete;

  double operator()(const Vec3& x) const;
  double smallest() const { return smallest_; }  // smallest surface size

  // Points to sample the field at for a background mesh: centres of the leaves of an octree
  // over [lo, hi] split until each leaf is no larger than twice the field at its centre.
  std::vector<Vec3> octree_samples(const Vec3& lo, const Vec3& hi) const;

 private:
  struct Tree;
  std::vector<Vec3> points_;
  std::vector<double> size_;
  double grading_;
  double max_edge_;
  double smallest_ = 0.0;
  std::unique_ptr<Tree> tree_;
};

}  // namespace skinmesh::volume::detail
