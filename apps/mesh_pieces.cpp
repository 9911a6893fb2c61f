#include "mesh_pieces.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <utility>

namespace skinmesh::apps {

namespace {

// 0, 1 or 2: the axis along which the vertices spread widest (the first of equals).
int longest_axis(const io::TriangleMeshView& mesh) {
  double low[3], high[3];
  std::fill(low, low + 3, std::numeric_limits<double>::infinity());
  std::fill(high, high + 3, -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < 3 * mesh.vertex_count; ++i) {
    low[i % 3] = std::min(low[i % 3], mesh.xyz[i]);
    high[i % 3] = std::max(high[i % 3], mesh.xyz[i]);
  }
  int axis = 0;
  for (int d = 1; d < 3; ++d) {
    if (high[d] - low[d] > high[axis] - low[axis]) axis = d;
  }
  return axis;
}

}  // namespace

std::vector<int> slab_pieces(const io::TriangleMeshView& mesh, int pieces) {
  const int axis = longest_axis(mesh);
  // Three times the centroid's coordinate: the same order, one division less.
  std::vector<std::pair<double, int>> ranked(mesh.triangle_count);
  for (std::size_t t = 0; t < mesh.triangle_count; ++t) {
    double key = 0.0;
    for (int k = 0; k < 3; ++k) key += mesh.xyz[3 * static_cast<std::size_t>(mesh.triangles[3 * t + k]) + axis];
    ranked[t] = {key, static_cast<int>(t)};
  }
  std::sort(ranked.begin(), ranked.end());
  std::vector<int> piece(mesh.triangle_count);
  const std::size_t n = mesh.triangle_count;
  for (std::size_t rank = 0; rank < n; ++rank) {
    piece[ranked[rank].second] = static_cast<int>(rank * static_cast<std::size_t>(pieces) / n);
  }
  return piece;
}

}  // namespace skinmesh::apps
