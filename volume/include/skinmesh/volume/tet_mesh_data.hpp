// The volume stage's result as the plain arrays the io writers take.
#pragma once

#include "skinmesh/io/volume_mesh_io.hpp"
#include "skinmesh/volume/volume.hpp"

namespace skinmesh::volume {

// Points, tets, regions and boundary triangles; with quality_arrays the per-tet
// min_dihedral, max_dihedral and radius_edge arrays of mesh-conventions.md as well (measured on
// the straight tets). A curved result (order 2) gives the second-order form: the edge nodes
// after the points, ten nodes per tet and six per triangle.
io::TetMeshData to_tet_mesh_data(const VolumeResult& result, bool quality_arrays = true);

}  // namespace skinmesh::volume
