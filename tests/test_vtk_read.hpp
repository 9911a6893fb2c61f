// Test helper: a VTK XML file read with one of VTK's readers, the reader's error code checked.
#pragma once

#include <filesystem>
#include <type_traits>

#include <gtest/gtest.h>
#include <vtkNew.h>
#include <vtkSmartPointer.h>

namespace skinmesh_test {

// The dataset Reader (vtkXMLPolyDataReader, vtkXMLPPolyDataReader, ...) reads from path.
template <class Reader>
auto read_vtk(const std::filesystem::path& path) {
  vtkNew<Reader> reader;
  reader->SetFileName(path.string().c_str());
  reader->Update();
  EXPECT_EQ(reader->GetErrorCode(), 0u) << path;
  using Output = std::remove_pointer_t<decltype(reader->GetOutput())>;
  return vtkSmartPointer<Output>(reader->GetOutput());
}

}  // namespace skinmesh_test
