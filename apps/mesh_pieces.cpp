#include "mesh_pieces.hpp"

#include <algorithm>
#include <limits>
#include <utility>

namespace skinmesh::apps {

namespace {

// 0, 1 or 2: the axis along which the points spread widest (the first of equals).
int longest_axis(const double* xyz, std::size_t points) {
  double low[3], high[3];
  std::fill(low, low + 3, std::numeric_limits<double>::infinity());
  std::fill(high, high + 3, -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < 3 * points; ++i) {
    low[i % 3] = std::min(low[i % 3], xyz[i]);
    high[i % 3] = std::max(high[i % 3], xyz[i]);
  }
  int axis = 0;
  for (int d = 1; d < 3; ++d) {
    if (high[d] - low[d] > high[axis] - low[axis]) axis = d;
  }
  return axis;
}

}  // namespace

std::vector<int> slab_pieces(const double* xyz, std::size_t points, const int* corners, int corners_per_cell,
                             std::size_t cells, int pieces) {
  const int axis = longest_axis(xyz, points);
  const auto n = static_cast<std::size_t>(corners_per_cell);
  // The sum of the corners' coordinates: the centroid's order, one division less.
  std::vector<std::pair<double, int>> ranked(cells);
  for (std::size_t c = 0; c < cells; ++c) {
    double key = 0.0;
    for (std::size_t k = 0; k < n; ++k) key += xyz[3 * static_cast<std::size_t>(corners[n * c + k]) + axis];
    ranked[c] = {key, static_cast<int>(c)};
  }
  std::sort(ranked.begin(), ranked.end());
  std::vector<int> piece(cells);
  for (std::size_t rank = 0; rank < cells; ++rank) {
    piece[ranked[rank].second] = static_cast<int>(rank * static_cast<std::size_t>(pieces) / cells);
  }
  return piece;
}

std::vector<int> slab_pieces(const io::TriangleMeshView& mesh, int pieces) {
  return slab_pieces(mesh.xyz, mesh.vertex_count, mesh.triangles, 3, mesh.triangle_count, pieces);
}

std::vector<int> slab_pieces(const io::TetMeshData& mesh, int pieces) {
  static_assert(sizeof(std::array<double, 3>) == 3 * sizeof(double) && sizeof(std::array<int, 4>) == 4 * sizeof(int),
                "points and tets are read as flat runs of numbers");
  return slab_pieces(mesh.points.empty() ? nullptr : mesh.points[0].data(), mesh.points.size(),
                     mesh.tets.empty() ? nullptr : mesh.tets[0].data(), 4, mesh.tets.size(), pieces);
}

}  // namespace skinmesh::apps
