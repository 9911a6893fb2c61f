#include "tet_faces.hpp"

#include <algorithm>

namespace skinmesh::volume::detail {

namespace {

std::array<int, 3> sorted_triple(int a, int b, int c) {
  std::array<int, 3> key{a, b, c};
  std::sort(key.begin(), key.end());
  return key;
}

}  // namespace

TetFaces::TetFaces(const std::vector<std::array<int, 4>>& tets)
    : neighbors_(tets.size(), {-1, -1, -1, -1}) {
  sorted_.reserve(4 * tets.size());
  for (std::size_t t = 0; t < tets.size(); ++t) {
    for (int f = 0; f < 4; ++f) {
      const auto& v = tets[t];
      sorted_.emplace_back(sorted_triple(v[kTetFace[f][0]], v[kTetFace[f][1]], v[kTetFace[f][2]]),
                           static_cast<int>(4 * t + f));
    }
  }
  std::sort(sorted_.begin(), sorted_.end());
  for (std::size_t i = 0; i < sorted_.size();) {
    std::size_t j = i + 1;
    while (j < sorted_.size() && sorted_[j].first == sorted_[i].first) ++j;
    if (j - i == 2) {
      const int a = sorted_[i].second, b = sorted_[i + 1].second;
      neighbors_[a / 4][a % 4] = b / 4;
      neighbors_[b / 4][b % 4] = a / 4;
    } else if (j - i > 2) {
      ++overshared_;
    }
    i = j;
  }
}

std::vector<int> TetFaces::find(int a, int b, int c) const {
  const std::array<int, 3> key = sorted_triple(a, b, c);
  auto it = std::lower_bound(sorted_.begin(), sorted_.end(), std::make_pair(key, -1));
  std::vector<int> faces;
  for (; it != sorted_.end() && it->first == key; ++it) faces.push_back(it->second);
  return faces;
}

std::array<int, 3> outward_face(const std::array<int, 4>& tet, int f) {
  return {tet[kTetFace[f][0]], tet[kTetFace[f][1]], tet[kTetFace[f][2]]};
}

bool tet_behind(const std::array<int, 3>& face, const std::array<int, 3>& triangle) {
  // Same orientation exactly when the triangle is a cyclic rotation of the outward face.
  for (int shift = 0; shift < 3; ++shift) {
    if (face[shift] == triangle[0] && face[(shift + 1) % 3] == triangle[1] &&
        face[(shift + 2) % 3] == triangle[2]) {
      return true;
    }
  }
  return false;
}

}  // namespace skinmesh::volume::detail
