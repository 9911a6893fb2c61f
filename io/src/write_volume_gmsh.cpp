// Gmsh 4.1 ASCII output. Each region id is a volume entity and each boundary id a surface
// entity, every entity in the physical group of its id, so dolfinx.io.gmshio and meshio
// (gmsh:physical) read the markers directly. All nodes sit in one block on the first volume
// entity: readers take node coordinates regardless of the entity they are listed under.
// Second-order meshes are written as tet10 and triangle6, in gmsh's node order.
#include <array>
#include <limits>
#include <map>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "skinmesh/io/volume_mesh_io.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace {

// Gmsh element types.
constexpr int kTriangle = 2;
constexpr int kTetrahedron = 4;
constexpr int kTriangle6 = 9;
constexpr int kTetrahedron10 = 11;

// Gmsh's tet10 lists the edges 01 12 20 03 23 13: VTK's last two edge nodes swapped. Its
// triangle6 is VTK's order.
constexpr int kGmshTet10FromVtk[10] = {0, 1, 2, 3, 4, 5, 6, 7, 9, 8};

// The nodes of tet t (4 or 10) in gmsh's order.
std::vector<int> tet_nodes(const TetMeshData& mesh, std::size_t t) {
  if (mesh.order != 2) return {mesh.tets[t].begin(), mesh.tets[t].end()};
  std::vector<int> nodes(10);
  for (int k = 0; k < 10; ++k) nodes[k] = mesh.tets10[t][kGmshTet10FromVtk[k]];
  return nodes;
}

// The nodes of triangle t (3 or 6) in gmsh's order.
std::vector<int> triangle_nodes(const TetMeshData& mesh, std::size_t t) {
  if (mesh.order != 2) return {mesh.triangles[t].begin(), mesh.triangles[t].end()};
  return {mesh.triangles6[t].begin(), mesh.triangles6[t].end()};
}

void put_element(std::ostream& out, std::size_t tag, const std::vector<int>& nodes) {
  out << tag;
  for (int v : nodes) out << ' ' << v + 1;
  out << '\n';
}

std::string region_name(int id) {
  switch (id) {
    case 1: return "molecule";
    case 2: return "solvent";
    case 3: return "cavity";
  }
  return "region_" + std::to_string(id);
}

std::string boundary_name(int id) {
  switch (id) {
    case 1: return "molecular_surface";
    case 2: return "outer_boundary";
    case 3: return "cavity_surface";
  }
  return "boundary_" + std::to_string(id);
}

using Box = std::array<double, 6>;  // min x y z, max x y z

Box empty_box() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  return {inf, inf, inf, -inf, -inf, -inf};
}

void grow(Box& box, const std::array<double, 3>& p) {
  for (int k = 0; k < 3; ++k) {
    box[k] = std::min(box[k], p[k]);
    box[3 + k] = std::max(box[3 + k], p[k]);
  }
}

void put_box(std::ostream& out, const Box& box) {
  for (double v : box) {
    out << ' ';
    detail::put_number(out, v);
  }
}

void write_body(std::ostream& out, const TetMeshData& mesh) {
  // Entities: id -> bounding box of its elements; volumes also list the surfaces they touch.
  std::map<int, Box> volumes, surfaces;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    auto [it, fresh] = volumes.try_emplace(mesh.tet_region[t], empty_box());
    (void)fresh;
    for (int v : tet_nodes(mesh, t)) grow(it->second, mesh.points[v]);
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    auto [it, fresh] = surfaces.try_emplace(mesh.triangle_boundary[t], empty_box());
    (void)fresh;
    for (int v : triangle_nodes(mesh, t)) grow(it->second, mesh.points[v]);
  }
  // A surface bounds a volume when one of its triangles shares its vertices with the volume.
  std::map<int, std::set<int>> point_volumes;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    for (int v : mesh.tets[t]) point_volumes[v].insert(mesh.tet_region[t]);
  }
  std::map<int, std::set<int>> bounding;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    std::set<int> common = point_volumes[mesh.triangles[t][0]];
    for (int k = 1; k < 3; ++k) {
      std::set<int> both;
      for (int r : point_volumes[mesh.triangles[t][k]]) {
        if (common.count(r) > 0) both.insert(r);
      }
      common = both;
    }
    for (int r : common) bounding[r].insert(mesh.triangle_boundary[t]);
  }

  out << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  out << "$PhysicalNames\n" << volumes.size() + surfaces.size() << '\n';
  for (const auto& entry : surfaces) out << "2 " << entry.first << " \"" << boundary_name(entry.first) << "\"\n";
  for (const auto& entry : volumes) out << "3 " << entry.first << " \"" << region_name(entry.first) << "\"\n";
  out << "$EndPhysicalNames\n";

  out << "$Entities\n0 0 " << surfaces.size() << ' ' << volumes.size() << '\n';
  for (const auto& [id, box] : surfaces) {
    out << id;
    put_box(out, box);
    out << " 1 " << id << " 0\n";
  }
  for (const auto& [id, box] : volumes) {
    out << id;
    put_box(out, box);
    out << " 1 " << id << ' ' << bounding[id].size();
    for (int s : bounding[id]) out << ' ' << s;
    out << '\n';
  }
  out << "$EndEntities\n";

  const std::size_t n = mesh.points.size();
  const int node_entity = volumes.empty() ? 1 : volumes.begin()->first;
  out << "$Nodes\n1 " << n << " 1 " << n << '\n';
  out << "3 " << node_entity << " 0 " << n << '\n';
  for (std::size_t i = 1; i <= n; ++i) out << i << '\n';
  for (const auto& p : mesh.points) {
    detail::put_point(out, p);
    out << '\n';
  }
  out << "$EndNodes\n";

  // Elements, one block per entity: triangles first, then tets; tags run on across blocks.
  const std::size_t total = mesh.triangles.size() + mesh.tets.size();
  out << "$Elements\n" << surfaces.size() + volumes.size() << ' ' << total << " 1 " << total << '\n';
  std::size_t tag = 1;
  for (const auto& entry : surfaces) {
    std::size_t count = 0;
    for (int b : mesh.triangle_boundary) count += b == entry.first;
    out << "2 " << entry.first << ' ' << (mesh.order == 2 ? kTriangle6 : kTriangle) << ' ' << count << '\n';
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      if (mesh.triangle_boundary[t] == entry.first) put_element(out, tag++, triangle_nodes(mesh, t));
    }
  }
  for (const auto& entry : volumes) {
    std::size_t count = 0;
    for (int r : mesh.tet_region) count += r == entry.first;
    out << "3 " << entry.first << ' ' << (mesh.order == 2 ? kTetrahedron10 : kTetrahedron) << ' ' << count << '\n';
    for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
      if (mesh.tet_region[t] == entry.first) put_element(out, tag++, tet_nodes(mesh, t));
    }
  }
  out << "$EndElements\n";
}

}  // namespace

void write_gmsh(const std::string& path, const TetMeshData& mesh) {
  check_tet_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { write_body(out, mesh); });
}

}  // namespace skinmesh::io
