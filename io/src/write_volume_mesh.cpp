// write_volume_mesh: checks the tet mesh and picks the writer(s) from the file's extension.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "skinmesh/io/volume_mesh_io.hpp"

namespace skinmesh::io {

namespace {

std::string lower_extension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

void check_indices(const int* v, int count, std::size_t points, const char* what, std::size_t i) {
  for (int k = 0; k < count; ++k) {
    if (v[k] < 0 || static_cast<std::size_t>(v[k]) >= points) {
      throw std::invalid_argument("tet mesh: " + std::string(what) + " " + std::to_string(i) +
                                  " has vertex index " + std::to_string(v[k]) + ", but there are " +
                                  std::to_string(points) + " points");
    }
  }
}

void check_markers(const std::vector<int>& markers, std::size_t expected, const char* what) {
  if (markers.size() != expected) {
    throw std::invalid_argument("tet mesh: " + std::string(what) + " has " +
                                std::to_string(markers.size()) + " entries, expected " +
                                std::to_string(expected));
  }
  for (std::size_t i = 0; i < markers.size(); ++i) {
    if (markers[i] <= 0) {
      throw std::invalid_argument("tet mesh: " + std::string(what) + " " + std::to_string(i) +
                                  " is " + std::to_string(markers[i]) + " (ids must be > 0)");
    }
  }
}

// Second-order nodes: one list per element, in range, starting with the element's vertices.
template <std::size_t N, std::size_t V>
void check_nodes(const std::vector<std::array<int, N>>& nodes, const std::vector<std::array<int, V>>& vertices,
                 std::size_t points, const char* what) {
  if (nodes.size() != vertices.size()) {
    throw std::invalid_argument("tet mesh: " + std::to_string(nodes.size()) + " second-order " + what +
                                "s for " + std::to_string(vertices.size()) + " " + what + "s");
  }
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    check_indices(nodes[i].data(), static_cast<int>(N), points, what, i);
    if (!std::equal(vertices[i].begin(), vertices[i].end(), nodes[i].begin())) {
      throw std::invalid_argument("tet mesh: second-order " + std::string(what) + " " + std::to_string(i) +
                                  " does not start with its vertices");
    }
  }
}

void check_second_order(const TetMeshData& mesh) {
  if (mesh.order != 1 && mesh.order != 2) {
    throw std::invalid_argument("tet mesh: order " + std::to_string(mesh.order) + " (1 or 2 only)");
  }
  if (mesh.order == 1) {
    if (!mesh.tets10.empty() || !mesh.triangles6.empty()) {
      throw std::invalid_argument("tet mesh: order 1 with second-order nodes");
    }
    return;
  }
  check_nodes(mesh.tets10, mesh.tets, mesh.points.size(), "tet");
  check_nodes(mesh.triangles6, mesh.triangles, mesh.points.size(), "triangle");
}

}  // namespace

void check_tet_mesh(const TetMeshData& mesh) {
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    check_indices(mesh.tets[t].data(), 4, mesh.points.size(), "tet", t);
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    check_indices(mesh.triangles[t].data(), 3, mesh.points.size(), "triangle", t);
  }
  check_markers(mesh.tet_region, mesh.tets.size(), "tet_region");
  check_markers(mesh.triangle_boundary, mesh.triangles.size(), "triangle_boundary");
  check_second_order(mesh);
  for (const auto& [name, values] : mesh.tet_arrays) {
    if (values.size() != mesh.tets.size()) {
      throw std::invalid_argument("tet mesh: array " + name + " has " +
                                  std::to_string(values.size()) + " entries, expected one per tet");
    }
  }
}

std::string boundary_path_for(const std::string& vtu_path, int order) {
  std::filesystem::path path(vtu_path);
  path.replace_extension(order == 2 ? ".boundary.vtu" : ".boundary.vtp");
  return path.string();
}

const std::vector<std::string>& volume_mesh_extensions() {
  static const std::vector<std::string> extensions = {".vtu", ".msh", ".mesh"};
  return extensions;
}

bool is_volume_mesh_path(const std::string& path) {
  const std::string extension = lower_extension(path);
  const auto& known = volume_mesh_extensions();
  return std::find(known.begin(), known.end(), extension) != known.end();
}

bool is_partitioned_volume_path(const std::string& path) { return lower_extension(path) == ".pvtu"; }

std::vector<std::string> write_volume_mesh(const std::string& path, const TetMeshData& mesh) {
  const std::string extension = lower_extension(path);
  if (extension == ".vtu") {
    const std::string boundary = boundary_path_for(path, mesh.order);
    write_vtu_with_boundary(path, boundary, mesh);
    return {path, boundary};
  }
  if (extension == ".msh") {
    write_gmsh(path, mesh);
    return {path};
  }
  if (extension == ".mesh") {
    write_medit(path, mesh);
    return {path};
  }
  throw std::invalid_argument("unknown volume mesh extension '" + extension + "' in " + path +
                              " (supported: .vtu, .msh, .mesh)");
}

}  // namespace skinmesh::io
