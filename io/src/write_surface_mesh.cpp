// write_surface_mesh: checks the mesh and picks the writer from the file's extension.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "skinmesh/io/surface_mesh_io.hpp"

namespace skinmesh::io {

namespace {

using Writer = void (*)(const std::string&, const TriangleMeshData&);

struct Format {
  const char* extension;
  Writer writer;
};

constexpr Format kFormats[] = {
    {".off", write_off}, {".ply", write_ply}, {".stl", write_stl},
    {".obj", write_obj}, {".vtp", write_vtp},
};

std::string lower_extension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

const Format* find_format(const std::string& path) {
  const std::string extension = lower_extension(path);
  for (const Format& format : kFormats) {
    if (extension == format.extension) return &format;
  }
  return nullptr;
}

std::string extension_list() {
  std::string list;
  for (const std::string& extension : surface_mesh_extensions()) {
    list += (list.empty() ? "" : ", ") + extension;
  }
  return list;
}

void check_size(std::size_t size, std::size_t expected, const char* array, const char* per) {
  if (size != 0 && size != expected) {
    throw std::invalid_argument(std::string("surface mesh: ") + array + " has " +
                                std::to_string(size) + " entries, expected 0 or one per " + per +
                                " (" + std::to_string(expected) + ")");
  }
}

}  // namespace

const std::vector<std::string>& surface_mesh_extensions() {
  static const std::vector<std::string> extensions = [] {
    std::vector<std::string> list;
    for (const Format& format : kFormats) list.emplace_back(format.extension);
    return list;
  }();
  return extensions;
}

bool is_surface_mesh_path(const std::string& path) { return find_format(path) != nullptr; }

void check_triangle_mesh(const TriangleMeshData& mesh) {
  const std::size_t n = mesh.vertices.size();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (const int v : mesh.triangles[t]) {
      if (v < 0 || static_cast<std::size_t>(v) >= n) {
        throw std::invalid_argument("surface mesh: triangle " + std::to_string(t) +
                                    " has vertex index " + std::to_string(v) + ", but there are " +
                                    std::to_string(n) + " vertices");
      }
    }
  }
  check_size(mesh.normals.size(), n, "normals", "vertex");
  check_size(mesh.local_length_scale.size(), n, "local_length_scale", "vertex");
  check_size(mesh.shell.size(), mesh.triangles.size(), "shell", "triangle");
}

void write_surface_mesh(const std::string& path, const TriangleMeshData& mesh) {
  const Format* format = find_format(path);
  if (format == nullptr) {
    throw std::invalid_argument("cannot write " + path + ": unknown surface mesh extension '" +
                                lower_extension(path) + "' (supported: " + extension_list() + ")");
  }
  format->writer(path, mesh);  // each writer checks the mesh itself
}

}  // namespace skinmesh::io
