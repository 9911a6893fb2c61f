// Our own writer of VTK XML files (UnstructuredGrid .vtu, PolyData .vtp) in the layout VTK's
// own writer produces with the project's settings: inline binary (base64), zlib-compressed in
// 32 KiB blocks, 64-bit block headers, little endian. VTK 9.1's vtkXMLWriter crashes (SIGSEGV
// or abort) when the disk fills up; this one writes through a checked std::ostream, so a
// failed write becomes an exception and write_atomically removes the temporary file.
#pragma once

#include <array>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace skinmesh::io::detail {

// One DataArray: its VTK type name and the values as little-endian bytes.
struct VtkArray {
  std::string name;
  const char* type = "Float64";  // Float64, Int32, Int64 or UInt8
  int components = 1;
  std::string bytes;
};

VtkArray vtk_array(const std::string& name, const std::vector<double>& values);
VtkArray vtk_array(const std::string& name, const std::vector<int>& values);  // Int32
VtkArray vtk_array(const std::string& name, const std::vector<std::array<double, 3>>& values);
VtkArray vtk_int64_array(const std::string& name, const std::vector<std::int64_t>& values);
VtkArray vtk_uint8_array(const std::string& name, const std::vector<std::uint8_t>& values);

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

// The connectivity and offsets arrays (VTK's end offsets, no leading 0) of cells with N
// vertices each.
template <std::size_t N>
std::vector<VtkArray> vtk_cell_arrays(const std::vector<std::array<int, N>>& cells) {
  std::vector<std::int64_t> connectivity, offsets;
  connectivity.reserve(N * cells.size());
  offsets.reserve(cells.size());
  for (const auto& cell : cells) {
    for (const int v : cell) connectivity.push_back(v);
    offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
  }
  return {vtk_int64_array("connectivity", connectivity), vtk_int64_array("offsets", offsets)};
}

}  // namespace skinmesh::io::detail
