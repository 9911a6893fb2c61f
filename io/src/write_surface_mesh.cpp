// write_surface_mesh: checks the mesh and picks the writer from the file's extension; the
// TriangleMeshData overloads of every writer, which write the data's view.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "skinmesh/io/surface_mesh_io.hpp"

namespace skinmesh::io {

namespace {

using Writer = void (*)(const std::string&, const TriangleMeshView&);

struct Format {
  const char* extension;
  Writer writer;
};

constexpr Format kFormats[] = {
    {".off", write_off}, {".ply", write_ply}, {".stl", write_stl},
    {".obj", write_obj}, {".vtp", write_vtp},
};

// The view's pointer to an optional array: null when it is empty.
template <class T>
const T* optional_data(const std::vector<T>& values) {
  return values.empty() ? nullptr : values.data();
}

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

bool is_partitioned_surface_path(const std::string& path) { return lower_extension(path) == ".pvtp"; }

TriangleMeshView TriangleMeshData::view() const {
  static_assert(sizeof(std::array<double, 3>) == 3 * sizeof(double) && sizeof(std::array<int, 3>) == 3 * sizeof(int),
                "the view reads the arrays as flat runs of numbers");
  check_size(normals.size(), vertices.size(), "normals", "vertex");
  check_size(local_length_scale.size(), vertices.size(), "local_length_scale", "vertex");
  check_size(shell.size(), triangles.size(), "shell", "triangle");
  TriangleMeshView view;
  view.vertex_count = vertices.size();
  view.xyz = vertices.empty() ? nullptr : vertices[0].data();
  view.triangle_count = triangles.size();
  view.triangles = triangles.empty() ? nullptr : triangles[0].data();
  view.normals = normals.empty() ? nullptr : normals[0].data();
  view.local_length_scale = optional_data(local_length_scale);
  view.shell = optional_data(shell);
  return view;
}

void check_triangle_mesh(const TriangleMeshView& mesh) {
  if ((mesh.vertex_count > 0 && mesh.xyz == nullptr) || (mesh.triangle_count > 0 && mesh.triangles == nullptr)) {
    throw std::invalid_argument("surface mesh: " + std::to_string(mesh.vertex_count) + " vertices and " +
                                std::to_string(mesh.triangle_count) + " triangles, but no array holds them");
  }
  const std::size_t n = mesh.vertex_count;
  for (std::size_t t = 0; t < mesh.triangle_count; ++t) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles[3 * t + k];
      if (v < 0 || static_cast<std::size_t>(v) >= n) {
        throw std::invalid_argument("surface mesh: triangle " + std::to_string(t) +
                                    " has vertex index " + std::to_string(v) + ", but there are " +
                                    std::to_string(n) + " vertices");
      }
    }
  }
}

void check_triangle_mesh(const TriangleMeshData& mesh) { check_triangle_mesh(mesh.view()); }

void write_surface_mesh(const std::string& path, const TriangleMeshView& mesh) {
  const Format* format = find_format(path);
  if (format == nullptr) {
    throw std::invalid_argument("cannot write " + path + ": unknown surface mesh extension '" +
                                lower_extension(path) + "' (supported: " + extension_list() + ")");
  }
  format->writer(path, mesh);  // each writer checks the mesh itself
}

void write_surface_mesh(const std::string& path, const TriangleMeshData& mesh) { write_surface_mesh(path, mesh.view()); }
void write_off(const std::string& path, const TriangleMeshData& mesh) { write_off(path, mesh.view()); }
void write_ply(const std::string& path, const TriangleMeshData& mesh) { write_ply(path, mesh.view()); }
void write_stl(const std::string& path, const TriangleMeshData& mesh) { write_stl(path, mesh.view()); }
void write_obj(const std::string& path, const TriangleMeshData& mesh) { write_obj(path, mesh.view()); }
void write_vtp(const std::string& path, const TriangleMeshData& mesh) { write_vtp(path, mesh.view()); }

}  // namespace skinmesh::io
