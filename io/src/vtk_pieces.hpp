// Partitioned VTK XML output (.pvtp, .pvtu): an index file naming one file per piece, each piece
// holding its cells and only the points they use, numbered locally, with the points' global ids.
// What the surface and volume writers share; internal to skinmesh_io.
#pragma once

#include <cstddef>
#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "vtk_xml_writer.hpp"

namespace skinmesh::io::detail {

// The cells of one piece and the points they use, by global index.
struct VtkPiece {
  int id = 0;
  const int* cells = nullptr;  // ascending cell indices
  std::size_t cell_count = 0;
  std::vector<int> points;     // ascending: local point i is global point points[i]
};

// What write_vtk_pieces needs of a mesh: its cells' nodes and the sections of a piece's file.
struct VtkPiecesSpec {
  const char* dataset = "PolyData";  // or "UnstructuredGrid"
  std::size_t points = 0;            // of the whole mesh
  std::size_t cells = 0;
  const int* nodes = nullptr;        // cell c's nodes: nodes[nodes_per_cell * c + k]
  int nodes_per_cell = 3;
  // The Piece element's counts and the sections of a piece's file, its points renumbered by
  // local (global index -> local index). Called with an empty piece too, for the index's
  // array declarations.
  std::function<std::string(const VtkPiece& piece)> piece_attributes;
  std::function<std::vector<VtkSection>(const VtkPiece& piece, const std::vector<int>& local)> sections;
};

// Float64 tuples `components` wide: tuple i (of `tuples`) is source tuple map[i], or tuple i
// without a map.
VtkArray gathered_tuples(const std::string& name, const double* source, std::size_t tuples, int components,
                         const int* map);
// Int32 values: value i is source[map[i]], or source[i] without a map.
VtkArray gathered_ints(const std::string& name, const int* source, std::size_t count, const int* map);
// A piece's point data `global_id` (Int64) and cell data `piece` (Int32).
VtkArray global_id_array(const VtkPiece& piece);
VtkArray piece_id_array(const VtkPiece& piece);
// The piece's connectivity (local point numbers) and offsets, N nodes per cell.
std::vector<VtkArray> piece_cell_arrays(const VtkPiece& piece, const int* nodes, int N, const std::vector<int>& local);

// Throws std::invalid_argument unless there is one piece id in [0, pieces) per cell.
void check_piece_ids(const std::vector<int>& piece_of_cell, std::size_t cells, int pieces);

// Writes the index at index_path (.pvtp or .pvtu) and its pieces (piece_path_for), with the
// files of `together` (e.g. a boundary file), all appearing together or not at all; creates the
// pieces' folder when missing and removes pieces of an earlier run with more pieces.
void write_vtk_pieces(const std::string& index_path, const VtkPiecesSpec& spec, const std::vector<int>& piece_of_cell,
                      int pieces,
                      std::vector<std::pair<std::string, std::function<void(std::ostream&)>>> together = {});

}  // namespace skinmesh::io::detail
