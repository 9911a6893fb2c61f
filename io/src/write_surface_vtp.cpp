// VTK XML PolyData (.vtp) through vtkXMLPolyDataWriter: binary, zlib-compressed, Float64 points,
// triangles as polys, point data `normal` (Float64 x3, also the Normals attribute so viewers
// shade with it) and `local_length_scale` (Float64), cell data `shell` (Int32). The array
// names are the ones ../shared/docs/mesh-conventions.md fixes.
#include <string>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataWriter.h>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "vtk_xml_writer.hpp"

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

void write_poly_data(const std::string& file, vtkPolyData* poly) {
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(poly);
  detail::run_vtk_xml_writer(writer, file);
}

}  // namespace

void write_vtp(const std::string& path, const TriangleMeshData& mesh) {
  check_triangle_mesh(mesh);
  const vtkSmartPointer<vtkPolyData> poly = make_poly_data(mesh);
  write_atomically(path, [&poly](const std::string& temp) { write_poly_data(temp, poly); });
}

}  // namespace skinmesh::io
