// `skinmesh surface -o NAME.pvtp --pieces N` and `skinmesh volume -o NAME.pvtu --pieces N` end
// to end, read back with VTK's parallel readers: the pieces together are the mesh the same run
// writes whole (.vtp, .vtu), they are slabs along the mesh's longest axis, and the same run gives
// the same files; --pieces without such an output is refused. (The shell test
// cli_surface_pieces.sh checks the surface's files, counts and refusals.)
#include <gtest/gtest.h>

#include <sys/wait.h>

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
#include <vtkDataSet.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPPolyDataReader.h>
#include <vtkXMLPUnstructuredGridReader.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "test_scratch.hpp"
#include "test_vtk_read.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kMolecule = std::string(SKINMESH_EXAMPLES) + "/gly.pqr";
const std::string kIon = std::string(SKINMESH_EXAMPLES) + "/born-ion.pqr";  // a volume in a second

using skinmesh_test::fresh_dir;

// The exit code of `skinmesh COMMAND MOLECULE -q -o OUTPUT OPTIONS`.
int run(const std::string& command, const std::string& molecule, const fs::path& output, const std::string& options) {
  const std::string line = std::string(SKINMESH_CLI) + " " + command + " " + molecule + " -q -o " + output.string() +
                           " " + options + " > /dev/null 2>&1";
  const int status = std::system(line.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int run_surface(const fs::path& output, const std::string& options = "") {
  return run("surface", kMolecule, output, options);
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The axis along which the points spread widest.
int longest_axis(vtkDataSet* data) {
  double bounds[6];
  data->GetBounds(bounds);
  int axis = 0;
  for (int d = 1; d < 3; ++d) {
    if (bounds[2 * d + 1] - bounds[2 * d] > bounds[2 * axis + 1] - bounds[2 * axis]) axis = d;
  }
  return axis;
}

// The global ids of cell c's points, in the cell's order.
std::vector<vtkIdType> global_nodes(vtkDataSet* parts, vtkDataArray* global, vtkIdType c) {
  vtkNew<vtkIdList> ids;
  parts->GetCellPoints(c, ids);
  std::vector<vtkIdType> nodes;
  for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) nodes.push_back(static_cast<vtkIdType>(global->GetTuple1(ids->GetId(k))));
  return nodes;
}

// The mean of cell c's points' coordinate along axis.
double centroid(vtkDataSet* data, vtkIdType c, int axis) {
  vtkNew<vtkIdList> ids;
  data->GetCellPoints(c, ids);
  double sum = 0.0;
  for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) sum += data->GetPoint(ids->GetId(k))[axis];
  return sum / static_cast<double>(ids->GetNumberOfIds());
}

// The pieces read together (parts) are the whole mesh: every point where its global id puts
// it, every cell of whole exactly once with its nodes in order and its cell data `marker`; and
// the pieces are slabs: each piece's cell centroids lie at or beyond the previous piece's along
// the longest axis (a rounded centroid may tie at a boundary).
void expect_pieces_are_the_whole_in_slabs(vtkDataSet* whole, vtkDataSet* parts, int pieces, const char* marker) {
  ASSERT_GT(whole->GetNumberOfCells(), 0);
  ASSERT_EQ(parts->GetNumberOfCells(), whole->GetNumberOfCells());
  vtkDataArray* global = parts->GetPointData()->GetArray("global_id");
  vtkDataArray* piece = parts->GetCellData()->GetArray("piece");
  vtkDataArray* mark = parts->GetCellData()->GetArray(marker);
  vtkDataArray* whole_mark = whole->GetCellData()->GetArray(marker);
  ASSERT_TRUE(global && piece && mark && whole_mark);
  for (vtkIdType i = 0; i < parts->GetNumberOfPoints(); ++i) {
    std::array<double, 3> p, q;
    parts->GetPoint(i, p.data());
    whole->GetPoint(static_cast<vtkIdType>(global->GetTuple1(i)), q.data());
    ASSERT_EQ(p, q) << "point " << i;
  }
  std::map<std::vector<vtkIdType>, vtkIdType> cell_of;
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < whole->GetNumberOfCells(); ++c) {
    whole->GetCellPoints(c, ids);
    cell_of[std::vector<vtkIdType>(ids->begin(), ids->end())] = c;
  }
  std::vector<int> seen(static_cast<std::size_t>(whole->GetNumberOfCells()), 0);
  const int axis = longest_axis(whole);
  std::vector<double> low(pieces, std::numeric_limits<double>::infinity());
  std::vector<double> high(pieces, -std::numeric_limits<double>::infinity());
  for (vtkIdType c = 0; c < parts->GetNumberOfCells(); ++c) {
    const auto found = cell_of.find(global_nodes(parts, global, c));
    ASSERT_NE(found, cell_of.end()) << "cell " << c << " is no cell of the whole mesh";
    ++seen[found->second];
    EXPECT_EQ(mark->GetTuple1(c), whole_mark->GetTuple1(found->second)) << "cell " << c;
    const int k = static_cast<int>(piece->GetTuple1(c));
    ASSERT_TRUE(k >= 0 && k < pieces) << "cell " << c;
    low[k] = std::min(low[k], centroid(parts, c, axis));
    high[k] = std::max(high[k], centroid(parts, c, axis));
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), whole->GetNumberOfCells()) << "a cell missing or twice";
  for (int k = 0; k + 1 < pieces; ++k) EXPECT_LE(high[k], low[k + 1] + 1e-12) << "pieces " << k << " and " << k + 1;
}

}  // namespace

TEST(CliPieces, PiecesAreTheWholeMeshInSlabs) {
  const fs::path dir = fresh_dir("slabs");
  ASSERT_EQ(run_surface(dir / "whole.vtp"), 0);
  ASSERT_EQ(run_surface(dir / "g.pvtp", "--pieces 3"), 0);
  expect_pieces_are_the_whole_in_slabs(skinmesh_test::read_vtk<vtkXMLPolyDataReader>(dir / "whole.vtp"),
                                       skinmesh_test::read_vtk<vtkXMLPPolyDataReader>(dir / "g.pvtp"), 3, "shell");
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

TEST(CliPieces, VolumePiecesAreTheWholeMeshInSlabs) {
  const fs::path dir = fresh_dir("volume");
  ASSERT_EQ(run("volume", kIon, dir / "whole.vtu", ""), 0);
  ASSERT_EQ(run("volume", kIon, dir / "m.pvtu", "--pieces 3"), 0);
  EXPECT_TRUE(fs::exists(dir / "m.boundary.vtp"));
  expect_pieces_are_the_whole_in_slabs(skinmesh_test::read_vtk<vtkXMLUnstructuredGridReader>(dir / "whole.vtu"),
                                       skinmesh_test::read_vtk<vtkXMLPUnstructuredGridReader>(dir / "m.pvtu"), 3,
                                       "region");
}

TEST(CliPieces, PiecesWithoutAPartitionedOutputAreRefused) {
  const fs::path dir = fresh_dir("refused");
  EXPECT_EQ(run("volume", kIon, dir / "m.vtu", "-o " + (dir / "m.msh").string() + " --pieces 3"), 105);
  EXPECT_EQ(run("volume", kIon, dir / "m.pvtu", "--pieces 0"), 105);
  EXPECT_EQ(run_surface(dir / "s.ply", "--pieces 2"), 105);
  EXPECT_TRUE(fs::is_empty(dir));
}
