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
  for (const auto& [name, values] : mesh.tet_arrays) {
    if (values.size() != mesh.tets.size()) {
      throw std::invalid_argument("tet mesh: array " + name + " has " +
                                  std::to_string(values.size()) + " entries, expected one per tet");
    }
  }
}

std::string boundary_path_for(const std::string& vtu_path) {
  std::filesystem::path path(vtu_path);
  path.replace_extension(".boundary.vtp");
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

std::vector<std::string> write_volume_mesh(const std::string& path, const TetMeshData& mesh) {
  const std::string extension = lower_extension(path);
  if (extension == ".vtu") {
    const std::string boundary = boundary_path_for(path);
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
