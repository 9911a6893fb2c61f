// Writers for triangle surface meshes: OFF, binary PLY, binary STL, OBJ and VTK XML PolyData
// (.vtp), picked by the file's extension. They take a plain mesh (no molecule, no skin model),
// and every file is written under a temporary name in the same folder and renamed into place
// when complete, so a reader never sees a half-written file (../shared/docs/mesh-conventions.md).
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace skinmesh::io {

// A triangle mesh held by the caller, seen through plain pointers, so the writers read it where
// it lies: a mesh of 10^7 triangles is never copied to be written. xyz holds x y z per vertex,
// triangles three vertex indices per triangle (counter-clockwise seen from outside). The
// optional arrays are null or hold one entry per vertex (normals: three doubles, unit length;
// local_length_scale, Angstrom) or per triangle (shell index). The arrays must outlive the
// writing; the view owns nothing.
struct TriangleMeshView {
  std::size_t vertex_count = 0;
  const double* xyz = nullptr;  // Angstrom
  std::size_t triangle_count = 0;
  const int* triangles = nullptr;
  const double* normals = nullptr;
  const double* local_length_scale = nullptr;
  const int* shell = nullptr;
};

// A triangle mesh as plain arrays. The optional arrays are either empty or have one entry per
// vertex (normals, local_length_scale) or per triangle (shell).
struct TriangleMeshData {
  std::vector<std::array<double, 3>> vertices;  // Angstrom
  std::vector<std::array<int, 3>> triangles;    // vertex indices, counter-clockwise seen from outside
  std::vector<std::array<double, 3>> normals;   // unit normal per vertex
  std::vector<double> local_length_scale;       // per vertex, Angstrom
  std::vector<int> shell;                       // shell index per triangle

  // The same mesh as a view (empty optional arrays become null). Throws std::invalid_argument
  // when an optional array has neither 0 entries nor one per vertex or triangle: a view could
  // not tell how long it is.
  TriangleMeshView view() const;
};

// A file could not be written. what() reads "cannot write PATH: reason".
class OutputError : public std::runtime_error {
 public:
  OutputError(std::string path, const std::string& reason);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The extensions write_surface_mesh understands, lower case with the dot: ".off", ".obj", ...
const std::vector<std::string>& surface_mesh_extensions();

// True when the path's extension (any case) is one of surface_mesh_extensions().
bool is_surface_mesh_path(const std::string& path);

// Writes the mesh in the format named by the path's extension (case-insensitive):
//   .off  OFF, vertices and triangles;
//   .ply  binary little-endian PLY, double coordinates, normals when given;
//   .stl  binary STL, one facet normal per triangle from its vertices (single precision);
//   .obj  Wavefront OBJ, with vn lines when normals are given;
//   .vtp  VTK XML PolyData, binary and zlib-compressed, Float64 points, point data `normal`
//         and `local_length_scale`, cell data `shell` (Int32), each when given.
// Throws std::invalid_argument for an unknown extension (listing the supported ones) or a
// malformed mesh (index out of range, optional array of the wrong size), OutputError when the
// file cannot be written; then no file is left behind and an existing file is untouched.
// The binary formats are written as they are produced, with no copy of the mesh: the .vtp
// holds at most one array's compressed bytes in memory.
void write_surface_mesh(const std::string& path, const TriangleMeshView& mesh);
void write_surface_mesh(const std::string& path, const TriangleMeshData& mesh);

// The single-format writers behind write_surface_mesh; they ignore the extension.
void write_off(const std::string& path, const TriangleMeshView& mesh);
void write_ply(const std::string& path, const TriangleMeshView& mesh);
void write_stl(const std::string& path, const TriangleMeshView& mesh);
void write_obj(const std::string& path, const TriangleMeshView& mesh);
void write_vtp(const std::string& path, const TriangleMeshView& mesh);
void write_off(const std::string& path, const TriangleMeshData& mesh);
void write_ply(const std::string& path, const TriangleMeshData& mesh);
void write_stl(const std::string& path, const TriangleMeshData& mesh);
void write_obj(const std::string& path, const TriangleMeshData& mesh);
void write_vtp(const std::string& path, const TriangleMeshData& mesh);

// Throws std::invalid_argument naming the first problem when the mesh is malformed (a vertex
// index out of range, a missing vertex or triangle array; for TriangleMeshData also an optional
// array of the wrong size).
void check_triangle_mesh(const TriangleMeshView& mesh);
void check_triangle_mesh(const TriangleMeshData& mesh);

// A VTK parallel PolyData set (.pvtp) that parallel codes read piece by piece: piece k is
// written as STEM_pieces/STEM_k.vtp next to pvtp_path (STEM its file name without the
// extension), holding the triangles t with piece_of_triangle[t] == k and only the vertices
// they use, numbered locally in the order of their global index. Each piece carries the
// arrays of write_vtp plus point data `global_id` (Int64, the vertex's index in the whole
// mesh) and cell data `piece` (Int32, k); the .pvtp names the pieces by relative paths. The
// folder is created when missing; the .pvtp and all pieces appear together or not at all
// (write_atomically_together). Throws std::invalid_argument for a malformed mesh, pieces < 1
// or a piece id out of range, OutputError when a file cannot be written (a character device
// too: the pieces need a folder).
void write_partitioned_vtp(const std::string& pvtp_path, const TriangleMeshView& mesh,
                           const std::vector<int>& piece_of_triangle, int pieces);

// The paths write_partitioned_vtp (and write_partitioned_vtu) write for an index path: the
// pieces' folder and piece k's file (.vtp for a .pvtp, .vtu for a .pvtu).
std::string pieces_folder_for(const std::string& pvtp_path);
std::string piece_path_for(const std::string& pvtp_path, int piece);

// True when the path's extension (any case) is .pvtp.
bool is_partitioned_surface_path(const std::string& path);

// Calls write(temp_path) with a fresh name in path's folder, then renames the result to path.
// When write throws, or the rename fails, the temporary file is removed and OutputError (or
// write's own exception when it is one already) propagates. Used by every writer here and for
// reports, so all outputs appear atomically.
void write_atomically(const std::string& path,
                      const std::function<void(const std::string& temp_path)>& write);

// Writes text to path atomically (write_atomically with a plain file stream).
void write_text_file(const std::string& path, const std::string& text);

// One file of write_atomically_together: its path and the function that fills a temporary.
struct AtomicOutput {
  std::string path;
  std::function<void(const std::string& temp_path)> write;
};

// Files that belong together (a .vtu and its .boundary.vtp) appear together or not at all:
// all are written to temporaries first; when one fails, every temporary is removed and no
// target is touched; then all are renamed.
void write_atomically_together(const std::vector<AtomicOutput>& outputs);

// Where the writers put an output, and what they refuse:
// - a symlink is written through: the file it points to (at the end of the chain) is
//   replaced, the link stays;
// - an existing character device (/dev/null, /dev/stdout) is written directly, without a
//   temporary (it cannot be renamed onto, and replacing it by a file would break it);
// - an existing directory, fifo, socket or block device is refused with OutputError.
// check_output_target throws that OutputError up front, before any work is done.
void check_output_target(const std::string& path);
// The file a write to path lands in: the end of its chain of symlinks, or path itself.
std::string resolve_output_path(const std::string& path);
bool is_character_device(const std::string& path);

// True when a and b name the same file: the same device and inode when both exist, else
// (neither exists) the same path once symlinks, "." and ".." are resolved.
bool same_file(const std::string& a, const std::string& b);

}  // namespace skinmesh::io
