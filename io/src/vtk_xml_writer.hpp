// Our own writer of VTK XML files (UnstructuredGrid .vtu, PolyData .vtp) in the layout VTK's
// own writer produces with the project's settings: inline binary (base64), zlib-compressed in
// 32 KiB blocks, 64-bit block headers, little endian. VTK 9.1's vtkXMLWriter crashes (SIGSEGV
// or abort) when the disk fills up; this one writes through a checked std::ostream, so a
// failed write becomes an exception and write_atomically removes the temporary file.
//
// The arrays are produced block by block as they are compressed (VtkArray::put), so no array
// is ever held uncompressed: the most memory one takes is its compressed bytes, which must be
// complete before its header (the compressed size of each block) can be written.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "write_surface_stream.hpp"

namespace skinmesh::io::detail {

// One DataArray: its VTK type name, its size, and put(first, count, out), which stores the
// scalar values first .. first + count - 1 (a tuple's components counted one by one) at out as
// little-endian bytes, value_size bytes each.
struct VtkArray {
  std::string name;
  const char* type = "Float64";  // Float64, Int32, Int64 or UInt8
  int components = 1;
  std::size_t values = 0;  // tuples times components
  std::size_t value_size = 8;
  std::function<void(std::size_t first, std::size_t count, unsigned char* out)> put;
};

// The VTK type name of the values a generated array stores.
template <class T>
constexpr const char* vtk_type_name() {
  if constexpr (std::is_same_v<T, double>) return "Float64";
  else if constexpr (std::is_same_v<T, std::int32_t>) return "Int32";
  else if constexpr (std::is_same_v<T, std::int64_t>) return "Int64";
  else {
    static_assert(std::is_same_v<T, std::uint8_t>, "Float64, Int32, Int64 or UInt8 only");
    return "UInt8";
  }
}

// An array of count scalars whose value i is value(i), stored as T; value is copied into the
// array and called while the file is written, so what it reads must outlive the writing.
template <class T, class Value>
VtkArray vtk_generated_array(std::string name, int components, std::size_t count, Value value) {
  VtkArray array{std::move(name), vtk_type_name<T>(), components, count, sizeof(T), {}};
  array.put = [value](std::size_t first, std::size_t n, unsigned char* out) {
    for (std::size_t i = 0; i < n; ++i) store_little_endian(static_cast<T>(value(first + i)), out + i * sizeof(T));
  };
  return array;
}

// Arrays over the caller's values (not copied: they must outlive the writing). tuples values
// of `components` doubles each (Float64), or ints (Int32).
VtkArray vtk_array(const std::string& name, const double* values, std::size_t tuples, int components = 1);
VtkArray vtk_array(const std::string& name, const int* values, std::size_t count);
VtkArray vtk_array(const std::string& name, const std::vector<double>& values);
VtkArray vtk_array(const std::string& name, const std::vector<int>& values);  // Int32
VtkArray vtk_array(const std::string& name, const std::vector<std::array<double, 3>>& values);
// count copies of one UInt8 (the cell types of a mesh of one cell kind).
VtkArray vtk_constant_array(const std::string& name, std::size_t count, std::uint8_t value);

// A section of a piece (PointData, CellData, Points, Cells, Polys) with its extra attributes
// (e.g. Normals="normal").
struct VtkSection {
  std::string tag;
  std::string attributes;
  std::vector<VtkArray> arrays;
};

// Writes a whole file: dataset is "UnstructuredGrid" or "PolyData", piece_attributes the
// Piece element's counts (NumberOfPoints="..." ...). Throws std::runtime_error as soon as the
// stream fails (disk full, I/O error).
void write_vtk_xml(std::ostream& out, const char* dataset, const std::string& piece_attributes,
                   const std::vector<VtkSection>& sections);

// The connectivity and offsets arrays (Int64; VTK's end offsets, no leading 0) of count cells
// with N vertices each, vertex k of cell c being vertex(N * c + k); generated as written.
template <class Vertex>
std::vector<VtkArray> vtk_cell_arrays(std::size_t count, int N, Vertex vertex) {
  const auto n = static_cast<std::int64_t>(N);
  return {vtk_generated_array<std::int64_t>("connectivity", 1, count * N, vertex),
          vtk_generated_array<std::int64_t>("offsets", 1, count,
                                            [n](std::size_t c) { return n * static_cast<std::int64_t>(c + 1); })};
}

// The same for cells stored as N ints each, in place (they must outlive the writing).
template <std::size_t N>
std::vector<VtkArray> vtk_cell_arrays(const std::vector<std::array<int, N>>& cells) {
  static_assert(sizeof(std::array<int, N>) == N * sizeof(int), "cells are read as a flat run of ints");
  const int* flat = cells.empty() ? nullptr : cells[0].data();
  return vtk_cell_arrays(cells.size(), static_cast<int>(N), [flat](std::size_t i) { return flat[i]; });
}

}  // namespace skinmesh::io::detail
