// Runs a VTK XML writer (PolyData, UnstructuredGrid) on one file with the project's settings:
// binary, zlib-compressed, 64-bit block headers (they cannot overflow on very large meshes).
// VTK reports failures as error events (printed to stderr without an observer); the first
// message, or the writer's error code, becomes the std::runtime_error thrown.
#pragma once

#include <string>

class vtkXMLWriter;

namespace skinmesh::io::detail {

void run_vtk_xml_writer(vtkXMLWriter* writer, const std::string& file);

}  // namespace skinmesh::io::detail
