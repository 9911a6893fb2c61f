// VTK XML PolyData (.vtp) through vtkXMLPolyDataWriter: binary, zlib-compressed, Float64 points,
// triangles as polys, point data `normal` (Float64 x3, also the Normals attribute so viewers
// shade with it) and `local_length_scale` (Float64), cell data `shell` (Int32). The array
// names are the ones ../shared/docs/mesh-conventions.md fixes.
#include <stdexcept>
#include <string>

#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkExecutive.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataWriter.h>

#include "skinmesh/io/surface_mesh_io.hpp"

namespace skinmesh::io {

namespace {

vtkSmartPointer<vtkPoints> make_points(const TriangleMeshData& mesh) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    points->SetPoint(static_cast<vtkIdType>(i), mesh.vertices[i].data());
  }
  return points;
}

vtkSmartPointer<vtkCellArray> make_triangles(const TriangleMeshData& mesh) {
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->AllocateExact(static_cast<vtkIdType>(mesh.triangles.size()),
                       static_cast<vtkIdType>(3 * mesh.triangles.size()));
  for (const auto& t : mesh.triangles) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    cells->InsertNextCell(3, ids);
  }
  return cells;
}

vtkSmartPointer<vtkDoubleArray> make_normals(const TriangleMeshData& mesh) {
  auto normals = vtkSmartPointer<vtkDoubleArray>::New();
  normals->SetName("normal");
  normals->SetNumberOfComponents(3);
  normals->SetNumberOfTuples(static_cast<vtkIdType>(mesh.normals.size()));
  for (std::size_t i = 0; i < mesh.normals.size(); ++i) {
    normals->SetTypedTuple(static_cast<vtkIdType>(i), mesh.normals[i].data());
  }
  return normals;
}

vtkSmartPointer<vtkDoubleArray> make_length_scale(const TriangleMeshData& mesh) {
  auto scale = vtkSmartPointer<vtkDoubleArray>::New();
  scale->SetName("local_length_scale");
  scale->SetNumberOfValues(static_cast<vtkIdType>(mesh.local_length_scale.size()));
  for (std::size_t i = 0; i < mesh.local_length_scale.size(); ++i) {
    scale->SetValue(static_cast<vtkIdType>(i), mesh.local_length_scale[i]);
  }
  return scale;
}

vtkSmartPointer<vtkIntArray> make_shell(const TriangleMeshData& mesh) {
  static_assert(sizeof(int) == 4, "VTK writes int arrays as Int32 only where int has 32 bits");
  auto shell = vtkSmartPointer<vtkIntArray>::New();
  shell->SetName("shell");
  shell->SetNumberOfValues(static_cast<vtkIdType>(mesh.shell.size()));
  for (std::size_t i = 0; i < mesh.shell.size(); ++i) {
    shell->SetValue(static_cast<vtkIdType>(i), mesh.shell[i]);
  }
  return shell;
}

vtkSmartPointer<vtkPolyData> make_poly_data(const TriangleMeshData& mesh) {
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(make_points(mesh));
  poly->SetPolys(make_triangles(mesh));
  if (!mesh.normals.empty()) poly->GetPointData()->SetNormals(make_normals(mesh));
  if (!mesh.local_length_scale.empty()) poly->GetPointData()->AddArray(make_length_scale(mesh));
  if (!mesh.shell.empty()) poly->GetCellData()->AddArray(make_shell(mesh));
  return poly;
}

// VTK reports failures as error events; without an observer it prints them to stderr. Keep the
// first message (the cause; the pipeline's "returned failure" follows it) for the exception.
void remember_error(vtkObject*, unsigned long, void* client_data, void* call_data) {
  auto* message = static_cast<std::string*>(client_data);
  if (message->empty()) *message = call_data ? static_cast<const char*>(call_data) : "unknown VTK error";
}

void write_poly_data(const std::string& file, vtkPolyData* poly) {
  std::string error_message;
  vtkNew<vtkCallbackCommand> on_error;
  on_error->SetCallback(remember_error);
  on_error->SetClientData(&error_message);

  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->AddObserver(vtkCommand::ErrorEvent, on_error);
  writer->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, on_error);
  writer->SetFileName(file.c_str());
  writer->SetInputData(poly);
  writer->SetDataModeToBinary();
  writer->SetCompressorTypeToZLib();
  writer->SetHeaderTypeToUInt64();  // block headers that cannot overflow on very large meshes
  const int ok = writer->Write();
  const unsigned long code = writer->GetErrorCode();
  if (ok == 1 && code == vtkErrorCode::NoError) return;
  if (error_message.empty()) error_message = vtkErrorCode::GetStringFromErrorCode(code);
  throw std::runtime_error(error_message);
}

}  // namespace

void write_vtp(const std::string& path, const TriangleMeshData& mesh) {
  check_triangle_mesh(mesh);
  const vtkSmartPointer<vtkPolyData> poly = make_poly_data(mesh);
  write_atomically(path, [&poly](const std::string& temp) { write_poly_data(temp, poly); });
}

}  // namespace skinmesh::io
