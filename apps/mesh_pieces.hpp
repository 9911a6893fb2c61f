// The pieces of a surface mesh written as a partitioned .pvtp (--pieces): slabs across the
// mesh's longest extent, so each piece is one compact band a parallel code can own.
#pragma once

#include <vector>

#include "skinmesh/io/surface_mesh_io.hpp"

namespace skinmesh::apps {

// --pieces when the output is a .pvtp and the option is not given.
constexpr int kDefaultPieces = 8;

// The piece (0 .. pieces - 1) of every triangle: the triangles ranked by their centroid's
// coordinate along the longest axis of the vertices' bounding box (ties by triangle index, so
// the same mesh always gives the same pieces), piece k takes ranks [k T / N, (k + 1) T / N)
// of the T triangles: N slabs whose triangle counts differ by at most one.
std::vector<int> slab_pieces(const io::TriangleMeshView& mesh, int pieces);

}  // namespace skinmesh::apps
