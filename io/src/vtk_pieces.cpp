#include "vtk_pieces.hpp"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace fs = std::filesystem;

namespace {

// Piece k of an index relative to the index's folder: STEM_pieces/STEM_k.vtp for a .pvtp,
// .vtu for a .pvtu (the index's extension without its p).
fs::path relative_piece_path(const std::string& index_path, int piece) {
  const fs::path path(index_path);
  const std::string stem = path.stem().string();
  const std::string extension = path.extension().string();
  const std::string piece_extension = extension.size() > 2 ? "." + extension.substr(2) : ".vtp";
  return fs::path(stem + "_pieces") / (stem + "_" + std::to_string(piece) + piece_extension);
}

}  // namespace

std::string pieces_folder_for(const std::string& pvtp_path) {
  return (fs::path(pvtp_path).parent_path() / relative_piece_path(pvtp_path, 0).parent_path()).string();
}

std::string piece_path_for(const std::string& pvtp_path, int piece) {
  return (fs::path(pvtp_path).parent_path() / relative_piece_path(pvtp_path, piece)).string();
}

namespace detail {

namespace {

// The cells sorted by piece (ascending within each), and where each piece starts in that order
// (pieces + 1 entries), by counting sort.
std::pair<std::vector<int>, std::vector<std::size_t>> cells_by_piece(const std::vector<int>& piece_of_cell, int pieces) {
  std::vector<std::size_t> start(static_cast<std::size_t>(pieces) + 1, 0);
  for (const int p : piece_of_cell) ++start[static_cast<std::size_t>(p) + 1];
  for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
  std::vector<std::size_t> next(start.begin(), start.end() - 1);
  std::vector<int> order(piece_of_cell.size());
  for (std::size_t c = 0; c < piece_of_cell.size(); ++c) order[next[piece_of_cell[c]]++] = static_cast<int>(c);
  return {std::move(order), std::move(start)};
}

// The points the piece's cells use, ascending; local (all -1 on entry) gets their local index.
// clear_local undoes it, so one scratch array serves every piece.
void collect_points(const VtkPiecesSpec& spec, VtkPiece& piece, std::vector<int>& local) {
  const auto n = static_cast<std::size_t>(spec.nodes_per_cell);
  for (std::size_t i = 0; i < piece.cell_count; ++i) {
    const int* nodes = spec.nodes + n * static_cast<std::size_t>(piece.cells[i]);
    for (std::size_t k = 0; k < n; ++k) {
      if (local[nodes[k]] >= 0) continue;
      local[nodes[k]] = 0;
      piece.points.push_back(nodes[k]);
    }
  }
  std::sort(piece.points.begin(), piece.points.end());
  for (std::size_t i = 0; i < piece.points.size(); ++i) local[piece.points[i]] = static_cast<int>(i);
}

void clear_local(const VtkPiece& piece, std::vector<int>& local) {
  for (const int p : piece.points) local[p] = -1;
}

// The index: the arrays every piece has (declared from an empty piece's sections) and the
// pieces' paths, relative to the index's folder as VTK's reader resolves them.
void put_index(std::ostream& out, const std::string& index_path, const VtkPiecesSpec& spec, int pieces) {
  const std::string dataset = std::string("P") + spec.dataset;
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"" << dataset
      << "\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" "
         "compressor=\"vtkZLibDataCompressor\">\n  <"
      << dataset << " GhostLevel=\"0\">\n";
  for (const VtkSection& section : spec.sections(VtkPiece{}, {})) {
    if (section.tag != "PointData" && section.tag != "CellData" && section.tag != "Points") continue;
    out << "    <P" << section.tag << (section.attributes.empty() ? "" : " ") << section.attributes << ">\n";
    for (const VtkArray& array : section.arrays) {
      out << "      <PDataArray type=\"" << array.type << "\" Name=\"" << array.name << '"';
      if (array.components != 1) out << " NumberOfComponents=\"" << array.components << '"';
      out << "/>\n";
    }
    out << "    </P" << section.tag << ">\n";
  }
  for (int k = 0; k < pieces; ++k) {
    out << "    <Piece Source=\"" << xml_escaped(relative_piece_path(index_path, k).string()) << "\"/>\n";
  }
  out << "  </" << dataset << ">\n</VTKFile>\n";
}

// Pieces a run with more pieces left in the folder (STEM_k.EXT, k >= pieces): the new index
// does not name them, and a reader that lists the folder would take them for part of the set.
void remove_stale_pieces(const std::string& index_path, int pieces) {
  const std::string prefix = fs::path(index_path).stem().string() + "_";
  const std::string suffix = relative_piece_path(index_path, 0).extension().string();
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(pieces_folder_for(index_path), error)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string number = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (number.size() > 9 || !std::all_of(number.begin(), number.end(), [](unsigned char c) { return std::isdigit(c); }))
      continue;
    if (std::stoi(number) >= pieces) fs::remove(entry.path(), error);
  }
}

}  // namespace

VtkArray gathered_tuples(const std::string& name, const double* source, std::size_t tuples, int components,
                         const int* map) {
  if (map == nullptr) return vtk_array(name, source, tuples, components);
  const auto c = static_cast<std::size_t>(components);
  return vtk_generated_array<double>(name, components, tuples * c, [source, map, c](std::size_t i) {
    return source[c * static_cast<std::size_t>(map[i / c]) + i % c];
  });
}

VtkArray gathered_ints(const std::string& name, const int* source, std::size_t count, const int* map) {
  if (map == nullptr) return vtk_array(name, source, count);
  return vtk_generated_array<std::int32_t>(name, 1, count, [source, map](std::size_t i) { return source[map[i]]; });
}

VtkArray global_id_array(const VtkPiece& piece) {
  const int* global = piece.points.data();
  return vtk_generated_array<std::int64_t>("global_id", 1, piece.points.size(),
                                           [global](std::size_t i) { return global[i]; });
}

VtkArray piece_id_array(const VtkPiece& piece) {
  const int id = piece.id;
  return vtk_generated_array<std::int32_t>("piece", 1, piece.cell_count, [id](std::size_t) { return id; });
}

std::vector<VtkArray> piece_cell_arrays(const VtkPiece& piece, const int* nodes, int N, const std::vector<int>& local) {
  const int* cells = piece.cells;
  const int* l = local.data();
  const auto n = static_cast<std::size_t>(N);
  return vtk_cell_arrays(piece.cell_count, N, [nodes, cells, l, n](std::size_t i) {
    return l[nodes[n * static_cast<std::size_t>(cells[i / n]) + i % n]];
  });
}

void check_piece_ids(const std::vector<int>& piece_of_cell, std::size_t cells, int pieces) {
  if (pieces < 1) throw std::invalid_argument("partitioned mesh: " + std::to_string(pieces) + " pieces (at least 1)");
  if (cells > static_cast<std::size_t>(INT_MAX))
    throw std::invalid_argument("partitioned mesh: more cells than an int can number");
  if (piece_of_cell.size() != cells) {
    throw std::invalid_argument("partitioned mesh: " + std::to_string(piece_of_cell.size()) + " piece ids for " +
                                std::to_string(cells) + " cells");
  }
  for (std::size_t c = 0; c < piece_of_cell.size(); ++c) {
    if (piece_of_cell[c] < 0 || piece_of_cell[c] >= pieces) {
      throw std::invalid_argument("partitioned mesh: cell " + std::to_string(c) + " is in piece " +
                                  std::to_string(piece_of_cell[c]) + ", but there are " + std::to_string(pieces) +
                                  " pieces");
    }
  }
}

void write_vtk_pieces(const std::string& index_path, const VtkPiecesSpec& spec, const std::vector<int>& piece_of_cell,
                      int pieces, std::vector<std::pair<std::string, std::function<void(std::ostream&)>>> together) {
  check_piece_ids(piece_of_cell, spec.cells, pieces);
  if (is_character_device(resolve_output_path(index_path)))
    throw OutputError(index_path, "a partitioned set needs a folder for its pieces, not a device");
  const auto sorted = cells_by_piece(piece_of_cell, pieces);
  const std::vector<int>& order = sorted.first;
  const std::vector<std::size_t>& start = sorted.second;
  std::vector<int> local(spec.points, -1);
  auto& files = together;
  files.emplace_back(index_path, [&](std::ostream& out) { put_index(out, index_path, spec, pieces); });
  for (int k = 0; k < pieces; ++k) {
    files.emplace_back(piece_path_for(index_path, k), [&, k](std::ostream& out) {
      VtkPiece piece;
      piece.id = k;
      piece.cells = order.data() + start[k];
      piece.cell_count = start[k + 1] - start[k];
      collect_points(spec, piece, local);
      write_vtk_xml(out, spec.dataset, spec.piece_attributes(piece), spec.sections(piece, local));
      clear_local(piece, local);
    });
  }
  const fs::path folder = pieces_folder_for(index_path);
  std::error_code error;
  const bool created = fs::create_directories(folder, error);
  if (error) throw OutputError(folder.string(), error.message());
  try {
    write_streams_atomically(files);
  } catch (...) {
    if (created) fs::remove(folder, error);  // empty again: the temporaries are gone
    throw;
  }
  remove_stale_pieces(index_path, pieces);
}

}  // namespace detail

}  // namespace skinmesh::io
