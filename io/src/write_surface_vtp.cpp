// VTK XML PolyData (.vtp) through our own checked VTK XML writer (vtk_xml_writer.hpp): binary,
// zlib-compressed, Float64 points, triangles as polys, point data `normal` (Float64 x3, also
// the Normals attribute so viewers shade with it) and `local_length_scale` (Float64), cell
// data `shell` (Int32). The array names are the ones ../shared/docs/mesh-conventions.md fixes.
// Also the partitioned form: a .pvtp index over one .vtp per piece, each piece with its own
// vertices and their global ids. Every array is generated from the view as it is written.
#include <algorithm>
#include <cctype>
#include <climits>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "vtk_xml_writer.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace {

namespace fs = std::filesystem;

// The triangles of one piece of a partitioned mesh and the vertices they use, by global index.
struct Piece {
  int id = 0;
  const int* triangles = nullptr;  // ascending
  std::size_t triangle_count = 0;
  std::vector<int> vertices;       // ascending: local vertex i is global vertex vertices[i]
};

// Float64 tuples `components` wide: tuple i is source tuple map[i], or tuple i without a map.
detail::VtkArray tuples_array(const std::string& name, const double* source, std::size_t tuples, int components,
                              const std::vector<int>* map) {
  if (map == nullptr) return detail::vtk_array(name, source, tuples, components);
  const int* m = map->data();
  const auto c = static_cast<std::size_t>(components);
  return detail::vtk_generated_array<double>(name, components, map->size() * c, [source, m, c](std::size_t i) {
    return source[c * static_cast<std::size_t>(m[i / c]) + i % c];
  });
}

// Int32 values: value i is source[map[i]], or source[i] without a map.
detail::VtkArray ints_array(const std::string& name, const int* source, std::size_t count, const int* map) {
  if (map == nullptr) return detail::vtk_array(name, source, count);
  return detail::vtk_generated_array<std::int32_t>(name, 1, count, [source, map](std::size_t i) { return source[map[i]]; });
}

std::string piece_attributes(std::size_t points, std::size_t polys) {
  return "NumberOfPoints=\"" + std::to_string(points) +
         "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" + std::to_string(polys) +
         "\"";
}

// The .vtp of the whole mesh (piece null) or of one piece, whose vertices are renumbered by
// local (global index -> local index).
void put_vtp(std::ostream& out, const TriangleMeshView& mesh, const Piece* piece, const std::vector<int>* local) {
  const std::vector<int>* vertices = piece ? &piece->vertices : nullptr;
  const int* triangles = piece ? piece->triangles : nullptr;
  const std::size_t points = piece ? piece->vertices.size() : mesh.vertex_count;
  const std::size_t polys = piece ? piece->triangle_count : mesh.triangle_count;
  std::vector<detail::VtkSection> sections;
  detail::VtkSection point_data{"PointData", mesh.normals ? "Normals=\"normal\"" : "", {}};
  if (piece) {
    const int* global = piece->vertices.data();
    point_data.arrays.push_back(detail::vtk_generated_array<std::int64_t>(
        "global_id", 1, points, [global](std::size_t i) { return global[i]; }));
  }
  if (mesh.normals) point_data.arrays.push_back(tuples_array("normal", mesh.normals, points, 3, vertices));
  if (mesh.local_length_scale)
    point_data.arrays.push_back(tuples_array("local_length_scale", mesh.local_length_scale, points, 1, vertices));
  sections.push_back(std::move(point_data));
  detail::VtkSection cell_data{"CellData", "", {}};
  if (mesh.shell) cell_data.arrays.push_back(ints_array("shell", mesh.shell, polys, triangles));
  if (piece) {
    const int id = piece->id;
    cell_data.arrays.push_back(detail::vtk_generated_array<std::int32_t>("piece", 1, polys, [id](std::size_t) { return id; }));
  }
  sections.push_back(std::move(cell_data));
  sections.push_back({"Points", "", {tuples_array("Points", mesh.xyz, points, 3, vertices)}});
  const int* corners = mesh.triangles;
  if (piece) {
    const int* l = local->data();
    sections.push_back({"Polys", "", detail::vtk_cell_arrays(polys, 3, [corners, triangles, l](std::size_t i) {
                          return l[corners[3 * static_cast<std::size_t>(triangles[i / 3]) + i % 3]];
                        })});
  } else {
    sections.push_back({"Polys", "", detail::vtk_cell_arrays(polys, 3, [corners](std::size_t i) { return corners[i]; })});
  }
  detail::write_vtk_xml(out, "PolyData", piece_attributes(points, polys), sections);
}

// --- partitioned output ---

void check_pieces(const TriangleMeshView& mesh, const std::vector<int>& piece_of_triangle, int pieces) {
  if (pieces < 1) throw std::invalid_argument("partitioned mesh: " + std::to_string(pieces) + " pieces (at least 1)");
  if (mesh.triangle_count > static_cast<std::size_t>(INT_MAX))
    throw std::invalid_argument("partitioned mesh: more triangles than an int can number");
  if (piece_of_triangle.size() != mesh.triangle_count) {
    throw std::invalid_argument("partitioned mesh: " + std::to_string(piece_of_triangle.size()) +
                                " piece ids for " + std::to_string(mesh.triangle_count) + " triangles");
  }
  for (std::size_t t = 0; t < piece_of_triangle.size(); ++t) {
    if (piece_of_triangle[t] < 0 || piece_of_triangle[t] >= pieces) {
      throw std::invalid_argument("partitioned mesh: triangle " + std::to_string(t) + " is in piece " +
                                  std::to_string(piece_of_triangle[t]) + ", but there are " +
                                  std::to_string(pieces) + " pieces");
    }
  }
}

// The triangles sorted by piece (ascending within each), and where each piece starts in that
// order (pieces + 1 entries), by counting sort.
std::pair<std::vector<int>, std::vector<std::size_t>> triangles_by_piece(const std::vector<int>& piece_of_triangle,
                                                                         int pieces) {
  std::vector<std::size_t> start(static_cast<std::size_t>(pieces) + 1, 0);
  for (const int p : piece_of_triangle) ++start[static_cast<std::size_t>(p) + 1];
  for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
  std::vector<std::size_t> next(start.begin(), start.end() - 1);
  std::vector<int> order(piece_of_triangle.size());
  for (std::size_t t = 0; t < piece_of_triangle.size(); ++t) order[next[piece_of_triangle[t]]++] = static_cast<int>(t);
  return {std::move(order), std::move(start)};
}

// The vertices the piece's triangles use, ascending; local (all -1 on entry) gets their local
// index. clear_local undoes it, so one scratch array serves every piece.
void collect_vertices(const TriangleMeshView& mesh, Piece& piece, std::vector<int>& local) {
  for (std::size_t i = 0; i < piece.triangle_count; ++i) {
    const int* corners = mesh.triangles + 3 * static_cast<std::size_t>(piece.triangles[i]);
    for (int k = 0; k < 3; ++k) {
      if (local[corners[k]] >= 0) continue;
      local[corners[k]] = 0;
      piece.vertices.push_back(corners[k]);
    }
  }
  std::sort(piece.vertices.begin(), piece.vertices.end());
  for (std::size_t i = 0; i < piece.vertices.size(); ++i) local[piece.vertices[i]] = static_cast<int>(i);
}

void clear_local(const Piece& piece, std::vector<int>& local) {
  for (const int v : piece.vertices) local[v] = -1;
}

// Piece k of a .pvtp relative to the .pvtp's folder: STEM_pieces/STEM_k.vtp.
fs::path relative_piece_path(const std::string& pvtp_path, int piece) {
  const std::string stem = fs::path(pvtp_path).stem().string();
  return fs::path(stem + "_pieces") / (stem + "_" + std::to_string(piece) + ".vtp");
}

// XML attribute text: the five characters XML reserves escaped.
std::string xml_escaped(const std::string& text) {
  std::string escaped;
  for (const char c : text) {
    switch (c) {
      case '&': escaped += "&amp;"; break;
      case '<': escaped += "&lt;"; break;
      case '>': escaped += "&gt;"; break;
      case '"': escaped += "&quot;"; break;
      case '\'': escaped += "&apos;"; break;
      default: escaped += c;
    }
  }
  return escaped;
}

// The .pvtp index: the arrays every piece has (types and names) and the pieces' paths,
// relative to the index's folder as VTK's reader resolves them.
void put_pvtp(std::ostream& out, const TriangleMeshView& mesh, const std::string& pvtp_path, int pieces) {
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PPolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">\n  <PPolyData GhostLevel=\"0\">\n";
  out << "    <PPointData" << (mesh.normals ? " Normals=\"normal\"" : "") << ">\n";
  out << "      <PDataArray type=\"Int64\" Name=\"global_id\"/>\n";
  if (mesh.normals) out << "      <PDataArray type=\"Float64\" Name=\"normal\" NumberOfComponents=\"3\"/>\n";
  if (mesh.local_length_scale) out << "      <PDataArray type=\"Float64\" Name=\"local_length_scale\"/>\n";
  out << "    </PPointData>\n    <PCellData>\n";
  if (mesh.shell) out << "      <PDataArray type=\"Int32\" Name=\"shell\"/>\n";
  out << "      <PDataArray type=\"Int32\" Name=\"piece\"/>\n    </PCellData>\n";
  out << "    <PPoints>\n      <PDataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"/>\n    </PPoints>\n";
  for (int k = 0; k < pieces; ++k) {
    out << "    <Piece Source=\"" << xml_escaped(relative_piece_path(pvtp_path, k).string()) << "\"/>\n";
  }
  out << "  </PPolyData>\n</VTKFile>\n";
}

// Pieces a run with more pieces left in the folder (STEM_k.vtp, k >= pieces): the new index
// does not name them, and a reader that lists the folder would take them for part of the set.
void remove_stale_pieces(const std::string& pvtp_path, int pieces) {
  const std::string prefix = fs::path(pvtp_path).stem().string() + "_";
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(pieces_folder_for(pvtp_path), error)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() + 4 || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - 4, 4, ".vtp") != 0)
      continue;
    const std::string number = name.substr(prefix.size(), name.size() - prefix.size() - 4);
    if (number.size() > 9 || !std::all_of(number.begin(), number.end(), [](unsigned char c) { return std::isdigit(c); }))
      continue;
    if (std::stoi(number) >= pieces) fs::remove(entry.path(), error);
  }
}

}  // namespace

void write_vtp(const std::string& path, const TriangleMeshView& mesh) {
  check_triangle_mesh(mesh);
  detail::write_stream_atomically(path, [&mesh](std::ostream& out) { put_vtp(out, mesh, nullptr, nullptr); });
}

std::string pieces_folder_for(const std::string& pvtp_path) {
  return (fs::path(pvtp_path).parent_path() / relative_piece_path(pvtp_path, 0).parent_path()).string();
}

std::string piece_path_for(const std::string& pvtp_path, int piece) {
  return (fs::path(pvtp_path).parent_path() / relative_piece_path(pvtp_path, piece)).string();
}

void write_partitioned_vtp(const std::string& pvtp_path, const TriangleMeshView& mesh,
                           const std::vector<int>& piece_of_triangle, int pieces) {
  check_triangle_mesh(mesh);
  check_pieces(mesh, piece_of_triangle, pieces);
  if (is_character_device(resolve_output_path(pvtp_path)))
    throw OutputError(pvtp_path, "a .pvtp set needs a folder for its pieces, not a device");
  const auto sorted = triangles_by_piece(piece_of_triangle, pieces);
  const std::vector<int>& order = sorted.first;
  const std::vector<std::size_t>& start = sorted.second;
  std::vector<int> local(mesh.vertex_count, -1);
  using Fill = std::function<void(std::ostream&)>;
  std::vector<std::pair<std::string, Fill>> files;
  files.emplace_back(pvtp_path, [&](std::ostream& out) { put_pvtp(out, mesh, pvtp_path, pieces); });
  for (int k = 0; k < pieces; ++k) {
    files.emplace_back(piece_path_for(pvtp_path, k), [&, k](std::ostream& out) {
      Piece piece;
      piece.id = k;
      piece.triangles = order.data() + start[k];
      piece.triangle_count = start[k + 1] - start[k];
      collect_vertices(mesh, piece, local);
      put_vtp(out, mesh, &piece, &local);
      clear_local(piece, local);
    });
  }
  const fs::path folder = pieces_folder_for(pvtp_path);
  std::error_code error;
  const bool created = fs::create_directories(folder, error);
  if (error) throw OutputError(folder.string(), error.message());
  try {
    detail::write_streams_atomically(files);
  } catch (...) {
    if (created) fs::remove(folder, error);  // empty again: the temporaries are gone
    throw;
  }
  remove_stale_pieces(pvtp_path, pieces);
}

}  // namespace skinmesh::io
