// VTK XML output of a tet mesh through VTK's own writers: the tets as an UnstructuredGrid
// (.vtu) and the boundary triangles as PolyData (.boundary.vtp) over the same points, both
// binary and zlib-compressed, with the array names mesh-conventions.md fixes.
#include <string>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "skinmesh/io/volume_mesh_io.hpp"
#include "vtk_xml_writer.hpp"

namespace skinmesh::io {

namespace {

static_assert(sizeof(int) == 4, "Int32 arrays are written from int");

vtkSmartPointer<vtkPoints> make_points(const TetMeshData& mesh) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.points.size()));
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    points->SetPoint(static_cast<vtkIdType>(i), mesh.points[i].data());
  }
  return points;
}

vtkSmartPointer<vtkIntArray> make_int_array(const char* name, const std::vector<int>& values) {
  auto array = vtkSmartPointer<vtkIntArray>::New();
  array->SetName(name);
  array->SetNumberOfValues(static_cast<vtkIdType>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) array->SetValue(static_cast<vtkIdType>(i), values[i]);
  return array;
}

vtkSmartPointer<vtkDoubleArray> make_double_array(const std::string& name, const std::vector<double>& values) {
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name.c_str());
  array->SetNumberOfValues(static_cast<vtkIdType>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) array->SetValue(static_cast<vtkIdType>(i), values[i]);
  return array;
}

}  // namespace

void write_vtu(const std::string& path, const TetMeshData& mesh) {
  check_tet_mesh(mesh);
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(make_points(mesh));
  grid->Allocate(static_cast<vtkIdType>(mesh.tets.size()));
  for (const auto& t : mesh.tets) {
    const vtkIdType ids[4] = {t[0], t[1], t[2], t[3]};
    grid->InsertNextCell(VTK_TETRA, 4, ids);
  }
  grid->GetCellData()->AddArray(make_int_array("region", mesh.tet_region));
  for (const auto& [name, values] : mesh.tet_arrays) {
    grid->GetCellData()->AddArray(make_double_array(name, values));
  }
  write_atomically(path, [&grid](const std::string& temp) {
    vtkNew<vtkXMLUnstructuredGridWriter> writer;
    writer->SetInputData(grid);
    detail::run_vtk_xml_writer(writer, temp);
  });
}

void write_boundary_vtp(const std::string& path, const TetMeshData& mesh) {
  check_tet_mesh(mesh);
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(make_points(mesh));
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->AllocateExact(static_cast<vtkIdType>(mesh.triangles.size()),
                       static_cast<vtkIdType>(3 * mesh.triangles.size()));
  for (const auto& t : mesh.triangles) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    cells->InsertNextCell(3, ids);
  }
  poly->SetPolys(cells);
  poly->GetCellData()->AddArray(make_int_array("boundary", mesh.triangle_boundary));
  write_atomically(path, [&poly](const std::string& temp) {
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetInputData(poly);
    detail::run_vtk_xml_writer(writer, temp);
  });
}

}  // namespace skinmesh::io
