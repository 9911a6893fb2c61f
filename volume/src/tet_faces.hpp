// Face adjacency of a tet mesh: which tets share each triangle, found by sorting the faces'
// vertex triples (no hash table, so memory stays at 16 bytes per tet face).
#pragma once

#include <array>
#include <cstddef>
#include <utility>
#include <vector>

namespace skinmesh::volume::detail {

// Local face f of a positively oriented tet is the face opposite its vertex f, listed so
// that its normal points out of the tet.
constexpr int kTetFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

class TetFaces {
 public:
  explicit TetFaces(const std::vector<std::array<int, 4>>& tets);

  // Tet across local face f of tet t, or -1 on the mesh's boundary.
  int neighbor(std::size_t t, int f) const { return neighbors_[t][f]; }
  // Faces shared by more than two tets (0 for a valid mesh).
  std::size_t overshared_faces() const { return overshared_; }

  // The tet faces (as 4 t + f) with the vertices of triangle (a, b, c): none, one or two.
  std::vector<int> find(int a, int b, int c) const;

 private:
  std::vector<std::pair<std::array<int, 3>, int>> sorted_;  // sorted vertex triple, 4 t + f
  std::vector<std::array<int, 4>> neighbors_;
  std::size_t overshared_ = 0;
};

// The face's vertices in its outward order (tet assumed positively oriented).
std::array<int, 3> outward_face(const std::array<int, 4>& tet, int f);

// True when triangle (a, b, c)'s normal points out of the tet owning outward face `face`,
// i.e. the tet is behind the triangle; false when it is in front. The face and the triangle
// must have the same vertices.
bool tet_behind(const std::array<int, 3>& face, const std::array<int, 3>& triangle);

}  // namespace skinmesh::volume::detail
