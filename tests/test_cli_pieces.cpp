// `skinmesh surface -o NAME.pvtp --pieces N` end to end, read back with VTK's parallel reader:
// the pieces together are the mesh the same run writes as one .vtp, they are slabs along the
// mesh's longest axis, and the same run gives the same files. (The shell test
// cli_surface_pieces.sh checks the files, counts and refusals.)
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPPolyDataReader.h>
#include <vtkXMLPolyDataReader.h>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "test_scratch.hpp"
#include "test_vtk_read.hpp"

namespace fs = std::filesystem;

namespace {

using Triple = std::array<vtkIdType, 3>;

const std::string kMolecule = std::string(SKINMESH_EXAMPLES) + "/gly.pqr";

using skinmesh_test::fresh_dir;

int run_surface(const fs::path& output, const std::string& options = "") {
  const std::string command =
      std::string(SKINMESH_CLI) + " surface " + kMolecule + " -q -o " + output.string() + " " + options + " > /dev/null";
  return std::system(command.c_str());
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

Triple cell_points(vtkPolyData* poly, vtkIdType cell) {
  vtkNew<vtkIdList> ids;
  poly->GetCellPoints(cell, ids);
  EXPECT_EQ(ids->GetNumberOfIds(), 3);
  return {ids->GetId(0), ids->GetId(1), ids->GetId(2)};
}

// The axis along which the points spread widest.
int longest_axis(vtkPolyData* poly) {
  double bounds[6];
  poly->GetBounds(bounds);
  int axis = 0;
  for (int d = 1; d < 3; ++d) {
    if (bounds[2 * d + 1] - bounds[2 * d] > bounds[2 * axis + 1] - bounds[2 * axis]) axis = d;
  }
  return axis;
}

}  // namespace

TEST(CliPieces, PiecesAreTheWholeMeshInSlabs) {
  const fs::path dir = fresh_dir("slabs");
  ASSERT_EQ(run_surface(dir / "whole.vtp"), 0);
  ASSERT_EQ(run_surface(dir / "g.pvtp", "--pieces 3"), 0);
  const vtkSmartPointer<vtkPolyData> whole = skinmesh_test::read_vtk<vtkXMLPolyDataReader>(dir / "whole.vtp");
  const vtkSmartPointer<vtkPolyData> parts = skinmesh_test::read_vtk<vtkXMLPPolyDataReader>(dir / "g.pvtp");
  ASSERT_GT(whole->GetNumberOfPolys(), 0);
  ASSERT_EQ(parts->GetNumberOfPolys(), whole->GetNumberOfPolys());

  vtkDataArray* global = parts->GetPointData()->GetArray("global_id");
  vtkDataArray* piece = parts->GetCellData()->GetArray("piece");
  vtkDataArray* shell = parts->GetCellData()->GetArray("shell");
  vtkDataArray* whole_shell = whole->GetCellData()->GetArray("shell");
  ASSERT_TRUE(global && piece && shell && whole_shell);
  for (vtkIdType i = 0; i < parts->GetNumberOfPoints(); ++i) {
    std::array<double, 3> p, q;
    parts->GetPoint(i, p.data());
    whole->GetPoint(static_cast<vtkIdType>(global->GetTuple1(i)), q.data());
    ASSERT_EQ(p, q) << "point " << i;
  }

  std::map<Triple, vtkIdType> triangle_of;
  for (vtkIdType t = 0; t < whole->GetNumberOfPolys(); ++t) triangle_of[cell_points(whole, t)] = t;
  std::vector<int> seen(static_cast<std::size_t>(whole->GetNumberOfPolys()), 0);
  const int axis = longest_axis(whole);
  std::array<double, 3> low, high;
  low.fill(std::numeric_limits<double>::infinity());
  high.fill(-std::numeric_limits<double>::infinity());
  for (vtkIdType c = 0; c < parts->GetNumberOfPolys(); ++c) {
    Triple local = cell_points(parts, c), triple;
    double centroid = 0.0;
    for (int k = 0; k < 3; ++k) {
      triple[k] = static_cast<vtkIdType>(global->GetTuple1(local[k]));
      centroid += parts->GetPoint(local[k])[axis] / 3.0;
    }
    const auto found = triangle_of.find(triple);
    ASSERT_NE(found, triangle_of.end()) << "cell " << c << " is no triangle of the whole mesh";
    ++seen[found->second];
    EXPECT_EQ(shell->GetTuple1(c), whole_shell->GetTuple1(found->second)) << "cell " << c;
    const int k = static_cast<int>(piece->GetTuple1(c));
    ASSERT_TRUE(k >= 0 && k < 3) << "cell " << c;
    low[k] = std::min(low[k], centroid);
    high[k] = std::max(high[k], centroid);
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), whole->GetNumberOfPolys()) << "a triangle missing or twice";
  // Slabs: each piece's centroids lie at or beyond the previous piece's along the axis (the
  // rounding of the centroid may tie at a boundary).
  for (int k = 0; k + 1 < 3; ++k) EXPECT_LE(high[k], low[k + 1] + 1e-12) << "pieces " << k << " and " << k + 1;
}

TEST(CliPieces, SameRunSameFiles) {
  const fs::path dir = fresh_dir("same");
  ASSERT_EQ(run_surface(dir / "a.pvtp", "--pieces 4"), 0);
  ASSERT_EQ(run_surface(dir / "b.pvtp", "--pieces 4"), 0);
  for (int k = 0; k < 4; ++k) {
    const std::string a = read_bytes(skinmesh::io::piece_path_for((dir / "a.pvtp").string(), k));
    EXPECT_FALSE(a.empty()) << "piece " << k;
    EXPECT_EQ(a, read_bytes(skinmesh::io::piece_path_for((dir / "b.pvtp").string(), k))) << "piece " << k;
  }
}
