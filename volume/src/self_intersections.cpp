// Self-intersection finder used to name the offending triangles when TetGen fails without
// saying which facets it could not handle (it often just aborts). CGAL's
// Polygon_mesh_processing::self_intersections with exact predicates does the work.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <iterator>
#include <utility>

#include "backends.hpp"

namespace skinmesh::volume::detail {

std::vector<std::array<int, 2>> find_self_intersections(const Domain& domain, std::size_t max_pairs) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
  Mesh mesh;
  std::vector<Mesh::Vertex_index> vertex;
  vertex.reserve(domain.points.size());
  for (const Vec3& p : domain.points) vertex.push_back(mesh.add_vertex({p.x(), p.y(), p.z()}));
  // Face index -> domain triangle; a triangle the halfedge structure cannot take (a
  // non-manifold one) is left out of the check.
  std::vector<int> triangle_of_face;
  for (std::size_t t = 0; t < domain.triangles.size(); ++t) {
    const auto& tri = domain.triangles[t];
    const Mesh::Face_index f = mesh.add_face(vertex[tri[0]], vertex[tri[1]], vertex[tri[2]]);
    if (f == Mesh::null_face()) continue;
    if (static_cast<std::size_t>(f) >= triangle_of_face.size()) triangle_of_face.resize(f + 1, -1);
    triangle_of_face[f] = static_cast<int>(t);
  }
  std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(mesh, std::back_inserter(pairs));
  std::vector<std::array<int, 2>> result;
  for (const auto& [f, g] : pairs) {
    if (result.size() >= max_pairs) break;
    result.push_back({triangle_of_face[f], triangle_of_face[g]});
  }
  return result;
}

}  // namespace skinmesh::volume::detail
