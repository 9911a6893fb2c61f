#include "skinmesh/volume/tet_mesh_data.hpp"

namespace skinmesh::volume {

io::TetMeshData to_tet_mesh_data(const VolumeResult& result, bool quality_arrays) {
  const VolumeMesh& mesh = result.mesh;
  io::TetMeshData data;
  data.points.reserve(mesh.points.size());
  for (const Vec3& p : mesh.points) data.points.push_back({p.x(), p.y(), p.z()});
  data.tets = mesh.tets;
  data.tet_region = mesh.tet_region;
  data.triangles = mesh.boundary_triangles;
  data.triangle_boundary = mesh.boundary_marker;
  // A curved mesh: its edge nodes follow the points, as CurvedMesh numbers them.
  if (!result.curved.tets.empty()) {
    for (const Vec3& p : result.curved.edge_nodes) data.points.push_back({p.x(), p.y(), p.z()});
    data.order = 2;
    data.tets10 = result.curved.tets;
    data.triangles6 = result.curved.triangles;
  }
  if (quality_arrays && result.tet_quality.min_dihedral.size() == mesh.tets.size()) {
    data.tet_arrays = {{"min_dihedral", result.tet_quality.min_dihedral},
                       {"max_dihedral", result.tet_quality.max_dihedral},
                       {"radius_edge", result.tet_quality.radius_edge}};
  }
  return data;
}

}  // namespace skinmesh::volume
