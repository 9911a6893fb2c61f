// The pieces of a mesh written as a partitioned .pvtp or .pvtu (--pieces): slabs across the
// mesh's longest extent, so each piece is one compact band a parallel code can own.
#pragma once

#include <cstddef>
#include <vector>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "skinmesh/io/volume_mesh_io.hpp"

namespace skinmesh::apps {

// --pieces when the output is a .pvtp or .pvtu and the option is not given.
constexpr int kDefaultPieces = 8;

// The piece (0 .. pieces - 1) of every cell: the cells ranked by their centroid's coordinate
// along the longest axis of the points' bounding box (ties by cell index, so the same mesh
// always gives the same pieces), piece k takes ranks [k C / N, (k + 1) C / N) of the C cells:
// N slabs whose cell counts differ by at most one. Cell c's corners are
// corners[corners_per_cell * c + k]; xyz holds x y z of each of the points.
std::vector<int> slab_pieces(const double* xyz, std::size_t points, const int* corners, int corners_per_cell,
                             std::size_t cells, int pieces);

// The slabs of a surface's triangles, and of a tet mesh's tets (by their four vertices).
std::vector<int> slab_pieces(const io::TriangleMeshView& mesh, int pieces);
std::vector<int> slab_pieces(const io::TetMeshData& mesh, int pieces);

}  // namespace skinmesh::apps
