// Tests of the surface mesh writers (skinmesh_io): an octahedron written in every format and read
// back (small readers here for OFF, OBJ, PLY and STL; VTK's own reader for VTP), and the atomic
// output: failed writes leave nothing behind and never touch an existing file. Writing from a
// view gives the files of before; a partitioned .pvtp (and a tet mesh's .pvtu) reads back whole
// through VTK's parallel readers.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkType.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPPolyDataReader.h>
#include <vtkXMLPUnstructuredGridReader.h>
#include <vtkXMLPolyDataReader.h>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "skinmesh/io/volume_mesh_io.hpp"
#include "test_scratch.hpp"
#include "test_vtk_read.hpp"

namespace io = skinmesh::io;
namespace fs = std::filesystem;

namespace {

using Point = std::array<double, 3>;
using Triangle = std::array<int, 3>;

using skinmesh_test::scratch_dir;

// A fresh empty folder per test, so leftover files are easy to spot.
fs::path test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path dir = scratch_dir() / (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::string> folder_entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Octahedron with corners at +-e_i around an off-centre point, outward triangles, every optional
// array filled with values that differ per entry.
io::TriangleMeshData octahedron() {
  io::TriangleMeshData m;
  const Point c{12.5, -3.25, 0.1};
  const Point dirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int i = 0; i < 6; ++i) {
    const Point& d = dirs[i];
    m.vertices.push_back({c[0] + d[0], c[1] + d[1], c[2] + d[2]});
    m.normals.push_back(d);
    m.local_length_scale.push_back(0.7 + 0.1 * i);
  }
  m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  m.shell = {0, 0, 0, 0, 1, 1, 2, 2};
  return m;
}

io::TriangleMeshData without_optional_arrays(io::TriangleMeshData m) {
  m.normals.clear();
  m.local_length_scale.clear();
  m.shell.clear();
  return m;
}

// --- tiny readers ---

struct ReadMesh {
  std::vector<Point> vertices;
  std::vector<Point> normals;
  std::vector<Triangle> triangles;
};

ReadMesh read_off(const fs::path& path) {
  std::ifstream in(path);
  std::string magic;
  std::size_t nv = 0, nf = 0, ne = 0;
  in >> magic >> nv >> nf >> ne;
  EXPECT_EQ(magic, "OFF");
  EXPECT_EQ(ne, 0u);
  ReadMesh m;
  m.vertices.resize(nv);
  for (Point& p : m.vertices) in >> p[0] >> p[1] >> p[2];
  m.triangles.resize(nf);
  for (Triangle& t : m.triangles) {
    int corners = 0;
    in >> corners >> t[0] >> t[1] >> t[2];
    EXPECT_EQ(corners, 3);
  }
  EXPECT_TRUE(in) << path;
  std::string rest;
  in >> rest;
  EXPECT_TRUE(rest.empty()) << "trailing text: " << rest;
  return m;
}

// Reads v, vn and f lines; faces as "a//a" or "a" (1-based), checking normal index = vertex index.
ReadMesh read_obj(const fs::path& path) {
  std::ifstream in(path);
  ReadMesh m;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string tag;
    fields >> tag;
    if (tag == "v" || tag == "vn") {
      Point p;
      fields >> p[0] >> p[1] >> p[2];
      (tag == "v" ? m.vertices : m.normals).push_back(p);
    } else if (tag == "f") {
      Triangle t;
      for (int& v : t) {
        std::string corner;
        fields >> corner;
        v = std::stoi(corner) - 1;
        const auto slashes = corner.find("//");
        if (slashes != std::string::npos) {
          EXPECT_EQ(std::stoi(corner.substr(slashes + 2)) - 1, v);
        }
      }
      m.triangles.push_back(t);
    } else {
      EXPECT_TRUE(tag.empty() || tag[0] == '#') << "unexpected line: " << line;
    }
  }
  return m;
}

template <class T>
T little_endian_at(const std::string& bytes, std::size_t& offset) {
  EXPECT_LE(offset + sizeof(T), bytes.size());
  std::uint64_t bits = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    bits |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[offset + i])) << (8 * i);
  }
  offset += sizeof(T);
  T value;
  if constexpr (sizeof(T) == 8) {
    std::memcpy(&value, &bits, 8);
  } else if constexpr (sizeof(T) == 4) {
    const auto narrow = static_cast<std::uint32_t>(bits);
    std::memcpy(&value, &narrow, 4);
  } else if constexpr (sizeof(T) == 2) {
    const auto narrow = static_cast<std::uint16_t>(bits);
    std::memcpy(&value, &narrow, 2);
  } else {
    const auto narrow = static_cast<std::uint8_t>(bits);
    std::memcpy(&value, &narrow, 1);
  }
  return value;
}

// Reads the PLY this project writes: header lines, then double vertices (with normals when the
// header lists nx) and uchar-counted int faces. header_out gets the header text.
ReadMesh read_ply(const fs::path& path, std::string* header_out = nullptr) {
  const std::string bytes = read_bytes(path);
  const std::string end = "end_header\n";
  const std::size_t header_end = bytes.find(end);
  EXPECT_NE(header_end, std::string::npos);
  const std::string header = bytes.substr(0, header_end + end.size());
  if (header_out) *header_out = header;
  EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  std::istringstream lines(header);
  std::string line;
  std::size_t nv = 0, nf = 0;
  bool normals = false;
  while (std::getline(lines, line)) {
    if (line.rfind("element vertex ", 0) == 0) nv = std::stoul(line.substr(15));
    if (line.rfind("element face ", 0) == 0) nf = std::stoul(line.substr(13));
    if (line == "property double nx") normals = true;
  }
  ReadMesh m;
  std::size_t offset = header.size();
  for (std::size_t i = 0; i < nv; ++i) {
    Point p;
    for (double& x : p) x = little_endian_at<double>(bytes, offset);
    m.vertices.push_back(p);
    if (!normals) continue;
    for (double& x : p) x = little_endian_at<double>(bytes, offset);
    m.normals.push_back(p);
  }
  for (std::size_t i = 0; i < nf; ++i) {
    EXPECT_EQ(little_endian_at<std::uint8_t>(bytes, offset), 3);
    Triangle t;
    for (int& v : t) v = little_endian_at<std::int32_t>(bytes, offset);
    m.triangles.push_back(t);
  }
  EXPECT_EQ(offset, bytes.size());
  return m;
}

// Binary STL: per triangle the facet normal and its corners, as floats.
struct StlFacet {
  std::array<float, 3> normal;
  std::array<std::array<float, 3>, 3> corners;
};

std::vector<StlFacet> read_stl(const fs::path& path) {
  const std::string bytes = read_bytes(path);
  EXPECT_GE(bytes.size(), 84u);
  EXPECT_NE(bytes.rfind("solid", 0), 0u) << "binary STL must not start with 'solid'";
  std::size_t offset = 80;
  const auto n = little_endian_at<std::uint32_t>(bytes, offset);
  EXPECT_EQ(bytes.size(), 84u + 50u * n);
  std::vector<StlFacet> facets(n);
  for (StlFacet& f : facets) {
    for (float& x : f.normal) x = little_endian_at<float>(bytes, offset);
    for (auto& corner : f.corners) {
      for (float& x : corner) x = little_endian_at<float>(bytes, offset);
    }
    EXPECT_EQ(little_endian_at<std::uint16_t>(bytes, offset), 0);
  }
  return facets;
}

vtkSmartPointer<vtkPolyData> read_vtp(const fs::path& path) { return skinmesh_test::read_vtk<vtkXMLPolyDataReader>(path); }

void expect_same_vertices(const std::vector<Point>& read, const std::vector<Point>& written) {
  ASSERT_EQ(read.size(), written.size());
  for (std::size_t i = 0; i < read.size(); ++i) EXPECT_EQ(read[i], written[i]) << "vertex " << i;
}

Point facet_normal(const io::TriangleMeshData& m, const Triangle& t) {
  const Point& a = m.vertices[t[0]];
  const Point& b = m.vertices[t[1]];
  const Point& c = m.vertices[t[2]];
  const Point u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  Point n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  for (double& x : n) x /= length;
  return n;
}

}  // namespace

TEST(SurfaceMeshIo, ListsItsFormats) {
  const std::vector<std::string> expected = {".off", ".ply", ".stl", ".obj", ".vtp"};
  EXPECT_EQ(io::surface_mesh_extensions(), expected);
  EXPECT_TRUE(io::is_surface_mesh_path("a/b/mesh.VTP"));
  EXPECT_FALSE(io::is_surface_mesh_path("mesh.vtu"));
  EXPECT_FALSE(io::is_surface_mesh_path("mesh"));
}

TEST(SurfaceMeshIo, Off) {
  const fs::path path = test_dir() / "octa.off";
  const io::TriangleMeshData mesh = octahedron();
  io::write_surface_mesh(path.string(), mesh);
  const ReadMesh read = read_off(path);
  expect_same_vertices(read.vertices, mesh.vertices);  // shortest round-trip text: exact
  EXPECT_EQ(read.triangles, mesh.triangles);
}

TEST(SurfaceMeshIo, ObjWithNormals) {
  const fs::path path = test_dir() / "octa.obj";
  const io::TriangleMeshData mesh = octahedron();
  io::write_surface_mesh(path.string(), mesh);
  const ReadMesh read = read_obj(path);
  expect_same_vertices(read.vertices, mesh.vertices);
  expect_same_vertices(read.normals, mesh.normals);
  EXPECT_EQ(read.triangles, mesh.triangles);
}

TEST(SurfaceMeshIo, ObjWithoutNormals) {
  const fs::path path = test_dir() / "octa.obj";
  io::write_surface_mesh(path.string(), without_optional_arrays(octahedron()));
  const ReadMesh read = read_obj(path);
  EXPECT_EQ(read.vertices.size(), 6u);
  EXPECT_TRUE(read.normals.empty());
  EXPECT_FALSE(contains(read_bytes(path), "//"));
  EXPECT_EQ(read.triangles, octahedron().triangles);
}

TEST(SurfaceMeshIo, BinaryPlyWithNormals) {
  const fs::path path = test_dir() / "octa.ply";
  const io::TriangleMeshData mesh = octahedron();
  io::write_surface_mesh(path.string(), mesh);
  std::string header;
  const ReadMesh read = read_ply(path, &header);
  EXPECT_TRUE(contains(header, "element vertex 6\n"));
  EXPECT_TRUE(contains(header, "element face 8\n"));
  EXPECT_TRUE(contains(header, "property list uchar int vertex_indices\n"));
  expect_same_vertices(read.vertices, mesh.vertices);
  expect_same_vertices(read.normals, mesh.normals);
  EXPECT_EQ(read.triangles, mesh.triangles);
}

TEST(SurfaceMeshIo, BinaryPlyWithoutNormals) {
  const fs::path path = test_dir() / "octa.ply";
  io::write_surface_mesh(path.string(), without_optional_arrays(octahedron()));
  std::string header;
  const ReadMesh read = read_ply(path, &header);
  EXPECT_FALSE(contains(header, "nx"));
  expect_same_vertices(read.vertices, octahedron().vertices);
  EXPECT_TRUE(read.normals.empty());
}

TEST(SurfaceMeshIo, BinaryStl) {
  const fs::path path = test_dir() / "octa.stl";
  const io::TriangleMeshData mesh = octahedron();
  io::write_surface_mesh(path.string(), mesh);
  const std::vector<StlFacet> facets = read_stl(path);
  ASSERT_EQ(facets.size(), mesh.triangles.size());
  for (std::size_t t = 0; t < facets.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const Point& p = mesh.vertices[mesh.triangles[t][k]];
      for (int d = 0; d < 3; ++d) EXPECT_EQ(facets[t].corners[k][d], static_cast<float>(p[d]));
    }
    // The facet normal follows the triangle's orientation: outward for the octahedron.
    const Point n = facet_normal(mesh, mesh.triangles[t]);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(facets[t].normal[d], n[d], 1e-6);
  }
}

TEST(SurfaceMeshIo, VtpWithArrays) {
  const fs::path path = test_dir() / "octa.vtp";
  const io::TriangleMeshData mesh = octahedron();
  io::write_surface_mesh(path.string(), mesh);

  const std::string xml = read_bytes(path);
  EXPECT_TRUE(contains(xml, "type=\"PolyData\""));
  EXPECT_TRUE(contains(xml, "compressor=\"vtkZLibDataCompressor\""));
  EXPECT_TRUE(contains(xml, "format=\"binary\""));
  EXPECT_FALSE(contains(xml, "format=\"ascii\""));

  const vtkSmartPointer<vtkPolyData> poly = read_vtp(path);
  ASSERT_EQ(poly->GetNumberOfPoints(), 6);
  ASSERT_EQ(poly->GetNumberOfPolys(), 8);
  EXPECT_EQ(poly->GetNumberOfCells(), 8);
  EXPECT_EQ(poly->GetPoints()->GetDataType(), VTK_DOUBLE);
  for (vtkIdType i = 0; i < 6; ++i) {
    Point p;
    poly->GetPoint(i, p.data());
    EXPECT_EQ(p, mesh.vertices[i]);
  }
  vtkNew<vtkIdList> ids;
  for (vtkIdType t = 0; t < 8; ++t) {
    poly->GetCellPoints(t, ids);
    ASSERT_EQ(ids->GetNumberOfIds(), 3);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(ids->GetId(k), mesh.triangles[t][k]);
  }

  vtkDataArray* normal = poly->GetPointData()->GetArray("normal");
  ASSERT_NE(normal, nullptr);
  EXPECT_EQ(normal->GetDataType(), VTK_DOUBLE);
  EXPECT_EQ(normal->GetNumberOfComponents(), 3);
  EXPECT_EQ(poly->GetPointData()->GetNormals(), normal);
  vtkDataArray* scale = poly->GetPointData()->GetArray("local_length_scale");
  ASSERT_NE(scale, nullptr);
  EXPECT_EQ(scale->GetDataType(), VTK_DOUBLE);
  EXPECT_EQ(scale->GetNumberOfComponents(), 1);
  vtkDataArray* shell = poly->GetCellData()->GetArray("shell");
  ASSERT_NE(shell, nullptr);
  EXPECT_EQ(shell->GetDataType(), VTK_INT);
  EXPECT_EQ(shell->GetDataTypeSize(), 4);
  EXPECT_EQ(poly->GetPointData()->GetNumberOfArrays(), 2);
  EXPECT_EQ(poly->GetCellData()->GetNumberOfArrays(), 1);
  for (vtkIdType i = 0; i < 6; ++i) {
    for (int d = 0; d < 3; ++d) EXPECT_EQ(normal->GetComponent(i, d), mesh.normals[i][d]);
    EXPECT_EQ(scale->GetTuple1(i), mesh.local_length_scale[i]);
  }
  for (vtkIdType t = 0; t < 8; ++t) EXPECT_EQ(shell->GetTuple1(t), mesh.shell[t]);
}

TEST(SurfaceMeshIo, VtpWithoutArrays) {
  const fs::path path = test_dir() / "octa.vtp";
  io::write_surface_mesh(path.string(), without_optional_arrays(octahedron()));
  const vtkSmartPointer<vtkPolyData> poly = read_vtp(path);
  EXPECT_EQ(poly->GetNumberOfPoints(), 6);
  EXPECT_EQ(poly->GetNumberOfPolys(), 8);
  EXPECT_EQ(poly->GetPointData()->GetNumberOfArrays(), 0);
  EXPECT_EQ(poly->GetCellData()->GetNumberOfArrays(), 0);
}

TEST(SurfaceMeshIo, ExtensionIsCaseInsensitive) {
  const fs::path dir = test_dir();
  io::write_surface_mesh((dir / "OCTA.OFF").string(), octahedron());
  EXPECT_EQ(read_off(dir / "OCTA.OFF").vertices.size(), 6u);
}

TEST(SurfaceMeshIo, UnknownExtensionListsSupportedOnes) {
  const fs::path dir = test_dir();
  for (const std::string name : {"mesh.vtu", "mesh", "mesh.off.gz"}) {
    try {
      io::write_surface_mesh((dir / name).string(), octahedron());
      ADD_FAILURE() << "no error for " << name;
    } catch (const std::invalid_argument& e) {
      EXPECT_TRUE(contains(e.what(), name)) << e.what();
      EXPECT_TRUE(contains(e.what(), ".off, .ply, .stl, .obj, .vtp")) << e.what();
    }
  }
  EXPECT_TRUE(folder_entries(dir).empty());
}

TEST(SurfaceMeshIo, MalformedMeshIsRejectedBeforeWriting) {
  const fs::path dir = test_dir();
  io::TriangleMeshData bad_index = octahedron();
  bad_index.triangles[3][2] = 6;
  io::TriangleMeshData bad_normals = octahedron();
  bad_normals.normals.pop_back();
  io::TriangleMeshData bad_shell = octahedron();
  bad_shell.shell.push_back(0);
  for (const std::string& extension : io::surface_mesh_extensions()) {
    const std::string path = (dir / ("bad" + extension)).string();
    EXPECT_THROW(io::write_surface_mesh(path, bad_index), std::invalid_argument) << extension;
    EXPECT_THROW(io::write_surface_mesh(path, bad_normals), std::invalid_argument) << extension;
    EXPECT_THROW(io::write_surface_mesh(path, bad_shell), std::invalid_argument) << extension;
  }
  EXPECT_TRUE(folder_entries(dir).empty());
}

TEST(SurfaceMeshIo, MissingFolderLeavesNoFile) {
  const fs::path dir = test_dir();
  for (const std::string& extension : io::surface_mesh_extensions()) {
    const fs::path path = dir / "no_such_folder" / ("octa" + extension);
    try {
      io::write_surface_mesh(path.string(), octahedron());
      ADD_FAILURE() << "no error for " << path;
    } catch (const io::OutputError& e) {
      EXPECT_EQ(e.path(), path.string());
      EXPECT_EQ(std::string(e.what()).rfind("cannot write " + path.string() + ": ", 0), 0u) << e.what();
    }
    EXPECT_FALSE(fs::exists(path));
  }
  EXPECT_TRUE(folder_entries(dir).empty());
}

TEST(SurfaceMeshIo, FailedRenameKeepsTheTargetAndRemovesTheTemporary) {
  // The target is a non-empty folder: every write goes to a temporary file first, and the
  // rename onto the folder fails.
  const fs::path dir = test_dir();
  for (const std::string& extension : io::surface_mesh_extensions()) {
    const fs::path target = dir / ("taken" + extension);
    fs::create_directory(target);
    std::ofstream(target / "keep.txt") << "keep";
    EXPECT_THROW(io::write_surface_mesh(target.string(), octahedron()), io::OutputError) << extension;
    EXPECT_TRUE(fs::is_directory(target));
    EXPECT_EQ(read_bytes(target / "keep.txt"), "keep");
  }
  EXPECT_EQ(folder_entries(dir).size(), io::surface_mesh_extensions().size());  // only the folders
}

TEST(SurfaceMeshIo, OverwritesAnExistingFileAndLeavesNoTemporaries) {
  const fs::path dir = test_dir();
  for (const std::string& extension : io::surface_mesh_extensions()) {
    const fs::path path = dir / ("octa" + extension);
    std::ofstream(path) << "old content";
    io::write_surface_mesh(path.string(), octahedron());
    EXPECT_NE(read_bytes(path), "old content") << extension;
  }
  std::vector<std::string> expected;
  for (const std::string& extension : io::surface_mesh_extensions()) expected.push_back("octa" + extension);
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(folder_entries(dir), expected);
}

TEST(SurfaceMeshIo, WriteAtomicallyRemovesThePartialFile) {
  const fs::path dir = test_dir();
  const fs::path path = dir / "report.json";
  std::string temp_seen;
  try {
    io::write_atomically(path.string(), [&temp_seen](const std::string& temp) {
      temp_seen = temp;
      std::ofstream(temp) << "partial";
      throw std::runtime_error("disk on fire");
    });
    ADD_FAILURE() << "no error";
  } catch (const io::OutputError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write " + path.string() + ": disk on fire");
  }
  EXPECT_EQ(fs::path(temp_seen).parent_path(), dir);  // same folder: the rename is atomic
  EXPECT_TRUE(folder_entries(dir).empty());
}

TEST(SurfaceMeshIo, WriteTextFile) {
  const fs::path dir = test_dir();
  io::write_text_file((dir / "a.json").string(), "{\"x\": 1}\n");
  EXPECT_EQ(read_bytes(dir / "a.json"), "{\"x\": 1}\n");
  EXPECT_THROW(io::write_text_file((dir / "missing" / "a.json").string(), "x"), io::OutputError);
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"a.json"});
}

TEST(SurfaceMeshIo, EmptyMesh) {
  const fs::path dir = test_dir();
  for (const std::string& extension : io::surface_mesh_extensions()) {
    io::write_surface_mesh((dir / ("empty" + extension)).string(), io::TriangleMeshData{});
  }
  EXPECT_TRUE(read_off(dir / "empty.off").vertices.empty());
  EXPECT_TRUE(read_stl(dir / "empty.stl").empty());
  EXPECT_EQ(read_vtp(dir / "empty.vtp")->GetNumberOfPoints(), 0);
}

// --- writing from a view ---

namespace {

// FNV-1a (64 bit) of a file's bytes: a fingerprint to hold files against.
std::uint64_t fingerprint(const fs::path& path) {
  std::uint64_t hash = 14695981039346656037ull;
  for (const char c : read_bytes(path)) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ull;
  }
  return hash;
}

// The mesh's arrays copied into flat runs of numbers, and a view of them: what a caller with
// its own mesh type (the CLI's SurfaceMesh) hands the writers.
struct FlatMesh {
  std::vector<double> xyz, normals, local_length_scale;
  std::vector<int> triangles, shell;
  io::TriangleMeshView view() const {
    io::TriangleMeshView v;
    v.vertex_count = xyz.size() / 3;
    v.xyz = xyz.data();
    v.triangle_count = triangles.size() / 3;
    v.triangles = triangles.data();
    v.normals = normals.empty() ? nullptr : normals.data();
    v.local_length_scale = local_length_scale.empty() ? nullptr : local_length_scale.data();
    v.shell = shell.empty() ? nullptr : shell.data();
    return v;
  }
};

FlatMesh flat(const io::TriangleMeshData& m) {
  FlatMesh f;
  for (const Point& p : m.vertices) f.xyz.insert(f.xyz.end(), p.begin(), p.end());
  for (const Point& n : m.normals) f.normals.insert(f.normals.end(), n.begin(), n.end());
  f.local_length_scale = m.local_length_scale;
  for (const Triangle& t : m.triangles) f.triangles.insert(f.triangles.end(), t.begin(), t.end());
  f.shell = m.shell;
  return f;
}

// The files the writers gave before they read views (commit 8f8e616, which copied the mesh
// first): the octahedron with and without its optional arrays. The .vtp's depend on zlib's
// deflate output at the default level, which zlib 1.2 has kept unchanged.
struct KnownFile {
  const char* extension;
  bool optional_arrays;
  std::uint64_t fingerprint;
};
constexpr KnownFile kKnownFiles[] = {
    {".off", true, 0xa0db99a25f4a41c4ull},  {".ply", true, 0x5d232e643052fef4ull},
    {".stl", true, 0xf4dfc1b0eb34d8a0ull},  {".obj", true, 0xfe565558d9f5222bull},
    {".vtp", true, 0x9de310109d7f57a5ull},  {".off", false, 0xa0db99a25f4a41c4ull},
    {".ply", false, 0xbb8c218d46cb2d01ull}, {".stl", false, 0xf4dfc1b0eb34d8a0ull},
    {".obj", false, 0x2f0afeb52e20f66aull}, {".vtp", false, 0xc24745872e7ff18eull},
};

}  // namespace

TEST(SurfaceMeshView, WritersGiveTheFilesTheCopyingWritersGave) {
  const fs::path dir = test_dir();
  for (const KnownFile& known : kKnownFiles) {
    const io::TriangleMeshData mesh = known.optional_arrays ? octahedron() : without_optional_arrays(octahedron());
    const FlatMesh arrays = flat(mesh);
    const std::string name = std::string(known.optional_arrays ? "full" : "bare") + known.extension;
    io::write_surface_mesh((dir / ("data_" + name)).string(), mesh);
    io::write_surface_mesh((dir / ("view_" + name)).string(), arrays.view());
    EXPECT_EQ(fingerprint(dir / ("data_" + name)), known.fingerprint) << name;
    EXPECT_EQ(read_bytes(dir / ("view_" + name)), read_bytes(dir / ("data_" + name))) << name;
  }
}

TEST(SurfaceMeshView, MalformedViewIsRejectedBeforeWriting) {
  const fs::path dir = test_dir();
  FlatMesh bad_index = flat(octahedron());
  bad_index.triangles[5] = -1;
  io::TriangleMeshView no_vertices = flat(octahedron()).view();
  no_vertices.xyz = nullptr;
  io::TriangleMeshView no_triangles = flat(octahedron()).view();
  no_triangles.triangles = nullptr;
  for (const std::string& extension : io::surface_mesh_extensions()) {
    const std::string path = (dir / ("bad" + extension)).string();
    EXPECT_THROW(io::write_surface_mesh(path, bad_index.view()), std::invalid_argument) << extension;
    EXPECT_THROW(io::write_surface_mesh(path, no_vertices), std::invalid_argument) << extension;
    EXPECT_THROW(io::write_surface_mesh(path, no_triangles), std::invalid_argument) << extension;
  }
  EXPECT_TRUE(folder_entries(dir).empty());
}

namespace {

// A torus grid of nu x nv vertices (2 nu nv triangles), with every optional array: large enough
// that each .vtp array spans several of the writer's 32 KiB blocks, with a partial last one.
FlatMesh torus(int nu, int nv) {
  FlatMesh m;
  const double pi = std::acos(-1.0);
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const double a = 2 * pi * i / nu, b = 2 * pi * j / nv;
      const Point n{std::cos(a) * std::cos(b), std::sin(a) * std::cos(b), std::sin(b)};
      m.normals.insert(m.normals.end(), n.begin(), n.end());
      m.xyz.insert(m.xyz.end(), {(30 + 10 * std::cos(b)) * std::cos(a), (30 + 10 * std::cos(b)) * std::sin(a),
                                 10 * std::sin(b)});
      m.local_length_scale.push_back(0.5 + 0.3 * std::sin(3 * a + b));
    }
  }
  const auto id = [nu, nv](int i, int j) { return (i % nu) * nv + j % nv; };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      m.triangles.insert(m.triangles.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.insert(m.triangles.end(), {id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      m.shell.insert(m.shell.end(), {i % 3, i % 3});
    }
  }
  return m;
}

// Point i of poly lies at vertex vertex_of(i) of mesh, with that vertex's normal and scale.
void expect_points_are_vertices(vtkPolyData* poly, const FlatMesh& mesh,
                                const std::function<std::size_t(vtkIdType)>& vertex_of) {
  vtkDataArray* normal = poly->GetPointData()->GetArray("normal");
  vtkDataArray* scale = poly->GetPointData()->GetArray("local_length_scale");
  ASSERT_TRUE(normal && scale);
  for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
    const std::size_t v = vertex_of(i);
    ASSERT_LT(v, mesh.xyz.size() / 3) << "point " << i;
    Point p;
    poly->GetPoint(i, p.data());
    for (int d = 0; d < 3; ++d) {
      ASSERT_EQ(p[d], mesh.xyz[3 * v + d]) << "point " << i;
      ASSERT_EQ(normal->GetComponent(i, d), mesh.normals[3 * v + d]) << "point " << i;
    }
    ASSERT_EQ(scale->GetTuple1(i), mesh.local_length_scale[v]) << "point " << i;
  }
}

}  // namespace

TEST(SurfaceMeshView, VtpOfManyBlocksReadsBack) {
  const fs::path path = test_dir() / "torus.vtp";
  const FlatMesh mesh = torus(97, 53);  // 5141 vertices: 123 kB of points, 4 blocks
  const io::TriangleMeshView view = mesh.view();
  io::write_vtp(path.string(), view);
  const vtkSmartPointer<vtkPolyData> poly = read_vtp(path);
  ASSERT_EQ(poly->GetNumberOfPoints(), static_cast<vtkIdType>(view.vertex_count));
  ASSERT_EQ(poly->GetNumberOfPolys(), static_cast<vtkIdType>(view.triangle_count));
  vtkDataArray* shell = poly->GetCellData()->GetArray("shell");
  ASSERT_NE(shell, nullptr);
  expect_points_are_vertices(poly, mesh, [](vtkIdType i) { return static_cast<std::size_t>(i); });
  vtkNew<vtkIdList> ids;
  for (vtkIdType t = 0; t < poly->GetNumberOfPolys(); ++t) {
    poly->GetCellPoints(t, ids);
    ASSERT_EQ(ids->GetNumberOfIds(), 3);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(ids->GetId(k), mesh.triangles[3 * t + k]) << "triangle " << t;
    ASSERT_EQ(shell->GetTuple1(t), mesh.shell[t]) << "triangle " << t;
  }
}

// --- partitioned .pvtp ---

namespace {

using Triple = std::array<vtkIdType, 3>;

// Scattered piece ids, so pieces are not runs of consecutive triangles.
std::vector<int> scattered_pieces(std::size_t triangles, int pieces) {
  std::vector<int> piece(triangles);
  for (std::size_t t = 0; t < triangles; ++t) piece[t] = static_cast<int>((t * 13 + t / 5) % pieces);
  return piece;
}

// The triangle index of each triangle's vertex triple (the torus has no two alike).
std::map<Triple, std::size_t> triangle_of_triple(const FlatMesh& mesh) {
  std::map<Triple, std::size_t> index;
  for (std::size_t t = 0; t < mesh.triangles.size() / 3; ++t)
    index[{mesh.triangles[3 * t], mesh.triangles[3 * t + 1], mesh.triangles[3 * t + 2]}] = t;
  return index;
}

vtkSmartPointer<vtkPolyData> read_pvtp(const fs::path& path) { return skinmesh_test::read_vtk<vtkXMLPPolyDataReader>(path); }

vtkDataArray* array_of(vtkFieldData* data, const char* name) {
  vtkDataArray* array = data->GetArray(name);
  EXPECT_NE(array, nullptr) << name;
  return array;
}

// Every triangle of the mesh exactly once in the union of the pieces, in its own orientation,
// with its shell and piece; every point at its global vertex's place with its data.
void expect_union_is_the_mesh(vtkPolyData* poly, const FlatMesh& mesh, const std::vector<int>& piece_of_triangle) {
  const std::size_t triangles = mesh.triangles.size() / 3;
  ASSERT_EQ(poly->GetNumberOfPolys(), static_cast<vtkIdType>(triangles));
  vtkDataArray* global = array_of(poly->GetPointData(), "global_id");
  vtkDataArray* shell = array_of(poly->GetCellData(), "shell");
  vtkDataArray* piece = array_of(poly->GetCellData(), "piece");
  ASSERT_TRUE(global && shell && piece);
  EXPECT_EQ(global->GetDataType(), VTK_LONG_LONG);
  EXPECT_EQ(piece->GetDataType(), VTK_INT);
  expect_points_are_vertices(poly, mesh, [global](vtkIdType i) { return static_cast<std::size_t>(global->GetTuple1(i)); });
  const std::map<Triple, std::size_t> index = triangle_of_triple(mesh);
  std::vector<int> seen(triangles, 0);
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < poly->GetNumberOfPolys(); ++c) {
    poly->GetCellPoints(c, ids);
    ASSERT_EQ(ids->GetNumberOfIds(), 3);
    Triple triple;
    for (int k = 0; k < 3; ++k) triple[k] = static_cast<vtkIdType>(global->GetTuple1(ids->GetId(k)));
    const auto found = index.find(triple);
    ASSERT_NE(found, index.end()) << "cell " << c << " is no triangle of the mesh";
    ++seen[found->second];
    EXPECT_EQ(shell->GetTuple1(c), mesh.shell[found->second]) << "cell " << c;
    EXPECT_EQ(piece->GetTuple1(c), piece_of_triangle[found->second]) << "cell " << c;
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(triangles)) << "a triangle missing or twice";
}

// Piece k's own file: only the vertices its triangles use, in ascending global order.
void expect_piece_holds_its_vertices_only(const fs::path& path, const FlatMesh& mesh,
                                          const std::vector<int>& piece_of_triangle, int k) {
  std::vector<vtkIdType> used;
  for (std::size_t t = 0; t < piece_of_triangle.size(); ++t) {
    if (piece_of_triangle[t] != k) continue;
    for (int c = 0; c < 3; ++c) used.push_back(mesh.triangles[3 * t + c]);
  }
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  const vtkSmartPointer<vtkPolyData> poly = read_vtp(path);
  ASSERT_EQ(poly->GetNumberOfPoints(), static_cast<vtkIdType>(used.size())) << path;
  vtkDataArray* global = array_of(poly->GetPointData(), "global_id");
  ASSERT_NE(global, nullptr);
  for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i)
    ASSERT_EQ(static_cast<vtkIdType>(global->GetTuple1(i)), used[i]) << path << " point " << i;
}

}  // namespace

TEST(PartitionedVtp, PiecesTogetherAreTheMesh) {
  const fs::path dir = test_dir();
  const FlatMesh mesh = torus(41, 23);
  const std::vector<int> piece_of_triangle = scattered_pieces(mesh.triangles.size() / 3, 4);
  io::write_partitioned_vtp((dir / "torus.pvtp").string(), mesh.view(), piece_of_triangle, 4);

  EXPECT_EQ(folder_entries(dir), (std::vector<std::string>{"torus.pvtp", "torus_pieces"}));
  EXPECT_EQ(folder_entries(dir / "torus_pieces"),
            (std::vector<std::string>{"torus_0.vtp", "torus_1.vtp", "torus_2.vtp", "torus_3.vtp"}));
  EXPECT_EQ(io::pieces_folder_for((dir / "torus.pvtp").string()), (dir / "torus_pieces").string());
  EXPECT_EQ(io::piece_path_for((dir / "torus.pvtp").string(), 2), (dir / "torus_pieces" / "torus_2.vtp").string());
  const std::string index = read_bytes(dir / "torus.pvtp");
  EXPECT_TRUE(contains(index, "<Piece Source=\"torus_pieces/torus_3.vtp\"/>"));
  EXPECT_TRUE(contains(index, "type=\"PPolyData\""));

  expect_union_is_the_mesh(read_pvtp(dir / "torus.pvtp"), mesh, piece_of_triangle);
  for (int k = 0; k < 4; ++k)
    expect_piece_holds_its_vertices_only(io::piece_path_for((dir / "torus.pvtp").string(), k), mesh, piece_of_triangle, k);
}

TEST(PartitionedVtp, EmptyPieceAndFewerPiecesThanBefore) {
  const fs::path dir = test_dir();
  const std::string path = (dir / "t.pvtp").string();
  const FlatMesh mesh = torus(9, 7);
  const std::size_t triangles = mesh.triangles.size() / 3;
  io::write_partitioned_vtp(path, mesh.view(), scattered_pieces(triangles, 5), 5);
  std::vector<int> piece_of_triangle(triangles);
  for (std::size_t t = 0; t < triangles; ++t) piece_of_triangle[t] = t % 2 == 0 ? 0 : 2;  // piece 1 empty
  io::write_partitioned_vtp(path, mesh.view(), piece_of_triangle, 3);
  // The two pieces of the earlier run that the new index does not name are gone.
  EXPECT_EQ(folder_entries(dir / "t_pieces"), (std::vector<std::string>{"t_0.vtp", "t_1.vtp", "t_2.vtp"}));
  EXPECT_EQ(read_vtp(io::piece_path_for(path, 1))->GetNumberOfPoints(), 0);
  expect_union_is_the_mesh(read_pvtp(path), mesh, piece_of_triangle);
}

TEST(PartitionedVtp, BadPieceIdsAreRejectedBeforeWriting) {
  const fs::path dir = test_dir();
  const std::string path = (dir / "t.pvtp").string();
  const FlatMesh mesh = torus(5, 4);
  const std::size_t triangles = mesh.triangles.size() / 3;
  EXPECT_THROW(io::write_partitioned_vtp(path, mesh.view(), std::vector<int>(triangles - 1, 0), 2), std::invalid_argument);
  EXPECT_THROW(io::write_partitioned_vtp(path, mesh.view(), std::vector<int>(triangles, 2), 2), std::invalid_argument);
  EXPECT_THROW(io::write_partitioned_vtp(path, mesh.view(), std::vector<int>(triangles, -1), 2), std::invalid_argument);
  EXPECT_THROW(io::write_partitioned_vtp(path, mesh.view(), std::vector<int>(triangles, 0), 0), std::invalid_argument);
  EXPECT_TRUE(folder_entries(dir).empty());
  EXPECT_TRUE(io::is_partitioned_surface_path("a/B.PVTP"));
  EXPECT_FALSE(io::is_partitioned_surface_path("a/b.vtp"));
}

// One piece cannot be written (its name is taken by a folder): no piece and no index appear,
// and the old index keeps its contents.
TEST(PartitionedVtp, AllFilesAppearTogetherOrNotAtAll) {
  const fs::path dir = test_dir();
  const std::string path = (dir / "t.pvtp").string();
  std::ofstream(path) << "old index";
  fs::create_directories(dir / "t_pieces" / "t_2.vtp");
  const FlatMesh mesh = torus(6, 5);
  EXPECT_THROW(io::write_partitioned_vtp(path, mesh.view(), scattered_pieces(mesh.triangles.size() / 3, 3), 3),
               io::OutputError);
  EXPECT_EQ(read_bytes(path), "old index");
  EXPECT_EQ(folder_entries(dir / "t_pieces"), std::vector<std::string>{"t_2.vtp"});
  EXPECT_EQ(folder_entries(dir), (std::vector<std::string>{"t.pvtp", "t_pieces"}));
  EXPECT_THROW(io::write_partitioned_vtp("/dev/null", mesh.view(), std::vector<int>(mesh.triangles.size() / 3, 0), 1),
               io::OutputError);
}

// --- partitioned .pvtu ---

namespace {

// n^3 unit cubes, six tets each around the cube's diagonal; region 1 for x < n / 2, else 2; a
// per-tet array; a few triangles (first faces of tets) as boundary. For order 2 the tets get
// ten nodes, the six beyond the vertices being other grid points: the writers only need them
// in range, and the pieces must carry them.
io::TetMeshData cube_tets(int n, int order) {
  io::TetMeshData m;
  const int s = n + 1;
  const auto id = [s](int x, int y, int z) { return (z * s + y) * s + x; };
  for (int z = 0; z < s; ++z)
    for (int y = 0; y < s; ++y)
      for (int x = 0; x < s; ++x) m.points.push_back({1.0 * x, 1.0 * y, 1.0 * z});
  const int paths[6][2][3] = {{{1, 0, 0}, {1, 1, 0}}, {{1, 0, 0}, {1, 0, 1}}, {{0, 1, 0}, {1, 1, 0}},
                              {{0, 1, 0}, {0, 1, 1}}, {{0, 0, 1}, {1, 0, 1}}, {{0, 0, 1}, {0, 1, 1}}};
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        for (const auto& path : paths) {
          m.tets.push_back({id(x, y, z), id(x + path[0][0], y + path[0][1], z + path[0][2]),
                            id(x + path[1][0], y + path[1][1], z + path[1][2]), id(x + 1, y + 1, z + 1)});
          m.tet_region.push_back(2 * x < n ? 1 : 2);
        }
  std::vector<double> quality;
  for (std::size_t t = 0; t < m.tets.size(); ++t) quality.push_back(0.25 * static_cast<double>(t));
  m.tet_arrays.push_back({"quality", quality});
  for (int t = 0; t < 10; ++t) {
    m.triangles.push_back({m.tets[t][0], m.tets[t][1], m.tets[t][2]});
    m.triangle_boundary.push_back(1 + t % 3);
  }
  m.order = order;
  if (order == 2) {
    const int far = static_cast<int>(m.points.size());
    for (const auto& tet : m.tets) {
      std::array<int, 10> nodes{tet[0], tet[1], tet[2], tet[3]};
      for (int k = 4; k < 10; ++k) nodes[k] = (tet[k % 4] * 7 + k) % far;
      m.tets10.push_back(nodes);
    }
    for (const auto& t : m.triangles) m.triangles6.push_back({t[0], t[1], t[2], t[0], t[1], t[2]});
  }
  return m;
}

vtkSmartPointer<vtkUnstructuredGrid> read_pvtu(const fs::path& path) { return skinmesh_test::read_vtk<vtkXMLPUnstructuredGridReader>(path); }

// Every tet exactly once in the union of the pieces, its nodes by global id in their order,
// with its region, tet array and piece; every point at its global point's place.
void expect_union_is_the_tet_mesh(vtkUnstructuredGrid* grid, const io::TetMeshData& mesh,
                                  const std::vector<int>& piece_of_tet) {
  ASSERT_EQ(grid->GetNumberOfCells(), static_cast<vtkIdType>(mesh.tets.size()));
  vtkDataArray* global = array_of(grid->GetPointData(), "global_id");
  vtkDataArray* region = array_of(grid->GetCellData(), "region");
  vtkDataArray* quality = array_of(grid->GetCellData(), "quality");
  vtkDataArray* piece = array_of(grid->GetCellData(), "piece");
  ASSERT_TRUE(global && region && quality && piece);
  for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i) {
    Point p;
    grid->GetPoint(i, p.data());
    ASSERT_EQ(p, mesh.points[static_cast<std::size_t>(global->GetTuple1(i))]) << "point " << i;
  }
  std::map<std::vector<vtkIdType>, std::size_t> index;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    if (mesh.order == 2) index[std::vector<vtkIdType>(mesh.tets10[t].begin(), mesh.tets10[t].end())] = t;
    else index[std::vector<vtkIdType>(mesh.tets[t].begin(), mesh.tets[t].end())] = t;
  }
  std::vector<int> seen(mesh.tets.size(), 0);
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c) {
    grid->GetCellPoints(c, ids);
    std::vector<vtkIdType> nodes;
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) nodes.push_back(static_cast<vtkIdType>(global->GetTuple1(ids->GetId(k))));
    const auto found = index.find(nodes);
    ASSERT_NE(found, index.end()) << "cell " << c << " is no tet of the mesh";
    ++seen[found->second];
    EXPECT_EQ(region->GetTuple1(c), mesh.tet_region[found->second]) << "cell " << c;
    EXPECT_EQ(quality->GetTuple1(c), mesh.tet_arrays[0].second[found->second]) << "cell " << c;
    EXPECT_EQ(piece->GetTuple1(c), piece_of_tet[found->second]) << "cell " << c;
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(mesh.tets.size())) << "a tet missing or twice";
}

}  // namespace

TEST(PartitionedVtu, PiecesTogetherAreTheMeshAndTheBoundaryIsWhole) {
  const fs::path dir = test_dir();
  const io::TetMeshData mesh = cube_tets(4, 1);
  const std::vector<int> piece_of_tet = scattered_pieces(mesh.tets.size(), 3);
  io::write_partitioned_vtu((dir / "m.pvtu").string(), mesh, piece_of_tet, 3);
  EXPECT_EQ(folder_entries(dir), (std::vector<std::string>{"m.boundary.vtp", "m.pvtu", "m_pieces"}));
  EXPECT_EQ(folder_entries(dir / "m_pieces"), (std::vector<std::string>{"m_0.vtu", "m_1.vtu", "m_2.vtu"}));
  EXPECT_TRUE(contains(read_bytes(dir / "m.pvtu"), "type=\"PUnstructuredGrid\""));
  expect_union_is_the_tet_mesh(read_pvtu(dir / "m.pvtu"), mesh, piece_of_tet);
  const vtkSmartPointer<vtkPolyData> boundary = read_vtp(dir / "m.boundary.vtp");
  EXPECT_EQ(boundary->GetNumberOfPoints(), static_cast<vtkIdType>(mesh.points.size()));
  EXPECT_EQ(boundary->GetNumberOfPolys(), static_cast<vtkIdType>(mesh.triangles.size()));
}

TEST(PartitionedVtu, SecondOrderPiecesCarryTheirMidEdgeNodes) {
  const fs::path dir = test_dir();
  const io::TetMeshData mesh = cube_tets(3, 2);
  const std::vector<int> piece_of_tet = scattered_pieces(mesh.tets.size(), 4);
  io::write_partitioned_vtu((dir / "q.pvtu").string(), mesh, piece_of_tet, 4);
  EXPECT_EQ(folder_entries(dir), (std::vector<std::string>{"q.boundary.vtu", "q.pvtu", "q_pieces"}));
  expect_union_is_the_tet_mesh(read_pvtu(dir / "q.pvtu"), mesh, piece_of_tet);
  EXPECT_THROW(io::write_partitioned_vtu((dir / "r.pvtu").string(), mesh, std::vector<int>(mesh.tets.size(), 4), 4),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "r_pieces"));
}
