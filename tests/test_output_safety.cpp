// Outputs never give a broken result with exit 0: two names of one file are refused, symlinks
// are written through, devices are not replaced, a full disk leaves no file (and .vtu with its
// .boundary.vtp appear together or not at all), a signal removes the temporaries, a lost stdout
// is exit 3, and the size guard and the option checks refuse before the work starts. The
// library is tested directly; the command line through the skinmesh program (SKINMESH_CLI).
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <vtkCell.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "skinmesh/io/read_molecule.hpp"
#include "skinmesh/io/surface_mesh_io.hpp"
#include "skinmesh/io/volume_mesh_io.hpp"
#include "test_scratch.hpp"

namespace fs = std::filesystem;
namespace io = skinmesh::io;

namespace {

const std::string kMolecules = std::string(SKINMESH_SHARED_DIR) + "/data/molecules/";

using skinmesh_test::fresh_dir;

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_all(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// The names in dir, temporaries (hidden files) included.
std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// A tet mesh of n random points (they compress poorly, so the files are about 24 n bytes).
io::TetMeshData random_tet_mesh(int n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(-50, 50);
  io::TetMeshData mesh;
  for (int i = 0; i < n; ++i) mesh.points.push_back({coordinate(rng), coordinate(rng), coordinate(rng)});
  for (int i = 0; i + 3 < n; i += 4) {
    mesh.tets.push_back({i, i + 1, i + 2, i + 3});
    mesh.tet_region.push_back(1 + (i / 4) % 3);
    mesh.triangles.push_back({i, i + 1, i + 2});
    mesh.triangle_boundary.push_back(1 + (i / 4) % 2);
  }
  std::vector<double> quality;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) quality.push_back(0.5 * static_cast<double>(t));
  mesh.tet_arrays.emplace_back("radius_edge", quality);
  return mesh;
}

// The skinmesh program with args (a shell command line); returns its exit code, and its
// stderr in *err when given. -1 when it died of a signal.
int run_cli(const std::string& args, std::string* err = nullptr, const std::string& stdout_to = "/dev/null") {
  const fs::path err_file = skinmesh_test::scratch_dir() / "cli_stderr.txt";
  const std::string command = std::string(SKINMESH_CLI) + " " + args + " > " + stdout_to + " 2> " + err_file.string();
  const int status = std::system(command.c_str());
  if (err) *err = read_all(err_file);
  if (status == -1 || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

std::string copy_molecule(const fs::path& dir, const std::string& name = "born-ion.pqr") {
  const fs::path copy = dir / name;
  fs::copy_file(kMolecules + name, copy, fs::copy_options::overwrite_existing);
  return copy.string();
}

// A small tmpfs of the given size at dir, for a full disk; false when mounting is not allowed.
bool mount_tmpfs(const fs::path& dir, const std::string& size) {
  const std::string command = "mount -t tmpfs -o size=" + size + " tmpfs " + dir.string() + " 2>/dev/null";
  return std::system(command.c_str()) == 0;
}

void unmount(const fs::path& dir) { std::system(("umount " + dir.string() + " 2>/dev/null").c_str()); }

}  // namespace

// --- the library ---

TEST(OutputTargets, SameFileSeesThroughSpellingsLinksAndHardLinks) {
  const fs::path dir = fresh_dir("same");
  const std::string a = (dir / "a.off").string();
  EXPECT_TRUE(io::same_file(a, (dir / "." / "a.off").string()));               // neither exists
  EXPECT_TRUE(io::same_file(a, (dir / "sub" / ".." / "a.off").string()));
  EXPECT_FALSE(io::same_file(a, (dir / "b.off").string()));
  write_all(a, "x");
  fs::create_hard_link(a, dir / "hard.off");
  fs::create_symlink("a.off", dir / "link.off");
  EXPECT_TRUE(io::same_file(a, (dir / "hard.off").string()));
  EXPECT_TRUE(io::same_file((dir / "link.off").string(), a));
  EXPECT_FALSE(io::same_file(a, (dir / "b.off").string()));
}

TEST(OutputTargets, SymlinkIsWrittenThroughNotReplaced) {
  const fs::path dir = fresh_dir("symlink");
  fs::create_directories(dir / "real");
  write_all(dir / "real" / "report.json", "old");
  fs::create_symlink("real/report.json", dir / "link.json");
  io::write_text_file((dir / "link.json").string(), "new\n");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir / "link.json")));
  EXPECT_EQ(read_all(dir / "real" / "report.json"), "new\n");
  EXPECT_EQ(listing(dir / "real"), std::vector<std::string>{"report.json"});  // the temporary went here, and is gone
  // A dangling link: the file it names is created.
  fs::create_symlink("real/new.json", dir / "dangling.json");
  io::write_text_file((dir / "dangling.json").string(), "made\n");
  EXPECT_EQ(read_all(dir / "real" / "new.json"), "made\n");
}

TEST(OutputTargets, CharacterDevicesAreWrittenDirectlyOthersRefused) {
  io::write_text_file("/dev/null", "nothing\n");
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "/dev/null was replaced";
  EXPECT_THROW(io::write_text_file("/dev/full", "nothing\n"), io::OutputError);

  const fs::path dir = fresh_dir("nonregular");
  fs::create_directories(dir / "folder.json");
  EXPECT_THROW(io::write_text_file((dir / "folder.json").string(), "x"), io::OutputError);
  EXPECT_TRUE(fs::is_directory(dir / "folder.json"));
  ASSERT_EQ(::mkfifo((dir / "pipe.json").c_str(), 0600), 0);
  EXPECT_THROW(io::check_output_target((dir / "pipe.json").string()), io::OutputError);
  EXPECT_THROW(io::write_text_file((dir / "pipe.json").string(), "x"), io::OutputError);
  EXPECT_TRUE(fs::is_fifo(dir / "pipe.json"));
}

TEST(OutputTargets, FilesThatBelongTogetherAppearTogetherOrNotAtAll) {
  const fs::path dir = fresh_dir("together");
  write_all(dir / "a.txt", "old a");
  const std::vector<io::AtomicOutput> outputs = {
      {(dir / "a.txt").string(), [](const std::string& temp) { write_all(temp, "new a"); }},
      {(dir / "b.txt").string(), [](const std::string&) { throw std::runtime_error("no space left"); }}};
  EXPECT_THROW(io::write_atomically_together(outputs), io::OutputError);
  EXPECT_EQ(listing(dir), std::vector<std::string>{"a.txt"});
  EXPECT_EQ(read_all(dir / "a.txt"), "old a");
}

TEST(OutputTargets, VtuOnDevFullIsAnErrorNotACrash) {
  const io::TetMeshData mesh = random_tet_mesh(400);
  EXPECT_THROW(io::write_vtu("/dev/full", mesh), io::OutputError);
  EXPECT_THROW(io::write_vtp("/dev/full", io::TriangleMeshData{mesh.points, mesh.triangles, {}, {}, {}}),
               io::OutputError);
}

// The disk fills up after the .vtu: neither file may stay (and old ones stay as they were).
TEST(OutputTargets, FullDiskLeavesNeitherVtuNorBoundary) {
  const io::TetMeshData mesh = random_tet_mesh(4000);
  const fs::path measure = fresh_dir("measure");
  io::write_volume_mesh((measure / "m.vtu").string(), mesh);
  const auto vtu_size = fs::file_size(measure / "m.vtu");
  const auto vtp_size = fs::file_size(measure / "m.boundary.vtp");
  ASSERT_GT(vtp_size, 16384u);

  const fs::path dir = fresh_dir("full");
  if (!mount_tmpfs(dir, "1m")) GTEST_SKIP() << "cannot mount a tmpfs (needs root)";
  struct Unmount {
    fs::path dir;
    ~Unmount() { unmount(dir); }
  } unmount_at_end{dir};
  write_all(dir / "m.vtu", "old vtu");
  // Room for the .vtu's temporary and a little more, not for the .boundary.vtp's.
  const auto room = vtu_size + 8192;
  const auto free_now = fs::space(dir).available;
  ASSERT_GT(free_now, room);
  write_all(dir / "filler", std::string(free_now - room, 'x'));
  ASSERT_LT(fs::space(dir).available, vtu_size + vtp_size);
  EXPECT_THROW(io::write_volume_mesh((dir / "m.vtu").string(), mesh), io::OutputError);
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"filler", "m.vtu"}));
  EXPECT_EQ(read_all(dir / "m.vtu"), "old vtu");
}

// The files our writer makes are what VTK's readers read: points, cells, every array.
TEST(OutputTargets, OwnVtkXmlWriterRoundTripsThroughVtkReaders) {
  const io::TetMeshData mesh = random_tet_mesh(40000);  // several 32 KiB blocks per array
  const fs::path dir = fresh_dir("roundtrip");
  io::write_volume_mesh((dir / "m.vtu").string(), mesh);
  vtkNew<vtkXMLUnstructuredGridReader> grid_reader;
  grid_reader->SetFileName((dir / "m.vtu").c_str());
  grid_reader->Update();
  vtkUnstructuredGrid* grid = grid_reader->GetOutput();
  ASSERT_EQ(grid->GetNumberOfPoints(), static_cast<vtkIdType>(mesh.points.size()));
  ASSERT_EQ(grid->GetNumberOfCells(), static_cast<vtkIdType>(mesh.tets.size()));
  const std::size_t last = mesh.points.size() - 1;
  double p[3];
  grid->GetPoint(static_cast<vtkIdType>(last), p);
  EXPECT_EQ(p[0], mesh.points[last][0]);
  EXPECT_EQ(p[2], mesh.points[last][2]);
  const std::size_t t = mesh.tets.size() - 1;
  EXPECT_EQ(grid->GetCellType(static_cast<vtkIdType>(t)), 10);
  EXPECT_EQ(grid->GetCell(static_cast<vtkIdType>(t))->GetPointId(3), mesh.tets[t][3]);
  EXPECT_EQ(grid->GetCellData()->GetArray("region")->GetTuple1(static_cast<vtkIdType>(t)), mesh.tet_region[t]);
  EXPECT_EQ(grid->GetCellData()->GetArray("radius_edge")->GetTuple1(static_cast<vtkIdType>(t)),
            mesh.tet_arrays[0].second[t]);
  vtkNew<vtkXMLPolyDataReader> poly_reader;
  poly_reader->SetFileName((dir / "m.boundary.vtp").c_str());
  poly_reader->Update();
  vtkPolyData* poly = poly_reader->GetOutput();
  ASSERT_EQ(poly->GetNumberOfPolys(), static_cast<vtkIdType>(mesh.triangles.size()));
  const std::size_t f = mesh.triangles.size() - 1;
  EXPECT_EQ(poly->GetCell(static_cast<vtkIdType>(f))->GetPointId(2), mesh.triangles[f][2]);
  EXPECT_EQ(poly->GetCellData()->GetArray("boundary")->GetTuple1(static_cast<vtkIdType>(f)), mesh.triangle_boundary[f]);
}

// SIGTERM (or SIGINT) in the middle of a write: the program dies of it, the temporary is gone.
TEST(OutputTargets, SignalWhileWritingRemovesTheTemporary) {
  for (const int sig : {SIGTERM, SIGINT}) {
    const fs::path dir = fresh_dir("signal" + std::to_string(sig));
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      io::write_text_file((dir / "first.json").string(), "done\n");  // installs the handlers
      io::write_atomically((dir / "mesh.off").string(), [sig](const std::string& temp) {
        write_all(temp, "half a mesh");
        ::raise(sig);
      });
      ::_exit(0);  // not reached
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the child ended without the signal";
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_EQ(listing(dir), std::vector<std::string>{"first.json"});
  }
}

// --- messages ---

TEST(Messages, MmcifLoopWithoutAColumnNamesIt) {
  const fs::path dir = fresh_dir("mmcif");
  write_all(dir / "no_seq.cif",
            "data_test\nloop_\n_atom_site.group_PDB\n_atom_site.id\n_atom_site.type_symbol\n"
            "_atom_site.label_atom_id\n_atom_site.label_comp_id\n_atom_site.label_asym_id\n"
            "_atom_site.Cartn_x\n_atom_site.Cartn_y\n_atom_site.Cartn_z\nATOM 1 C CA ALA A 0.0 0.0 0.0\n");
  try {
    io::read_molecule((dir / "no_seq.cif").string());
    FAIL() << "read a loop without auth_seq_id";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no column _atom_site.auth_seq_id"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("no atoms found"), std::string::npos) << e.what();
  }
}

TEST(Messages, WatersNameTheOption) {
  const fs::path dir = fresh_dir("water");
  write_all(dir / "water.pqr", "ATOM      1  O   HOH     1       0.000   0.000   0.000  0.00 1.52\n");
  try {
    io::read_molecule((dir / "water.pqr").string());
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--keep-water"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("ReadOptions"), std::string::npos) << e.what();
  }
}

// --- the command line ---

TEST(CliOutputs, ReportSpelledLikeTheMeshIsRefused) {
  const fs::path dir = fresh_dir("cli_same");
  const std::string mol = copy_molecule(dir);
  std::string err;
  EXPECT_EQ(run_cli("surface " + mol + " -q -o " + (dir / "s.off").string() + " --report " + (dir / "." / "s.off").string(), &err), 105) << err;
  EXPECT_NE(err.find("same file"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "s.off"));
  EXPECT_EQ(run_cli("volume " + mol + " -q -o " + (dir / "o.vtu").string() + " --report " + (dir / "o.boundary.vtp").string(), &err), 105) << err;
  EXPECT_EQ(run_cli("volume " + mol + " -q -o " + (dir / "a.vtu").string() + " -o " + (dir / "." / "a.vtu").string(), &err), 105) << err;
  EXPECT_EQ(run_cli("compare " + mol + " -q --svg " + (dir / "c.svg").string() + " --report " + (dir / "." / "c.svg").string(), &err), 105) << err;
  EXPECT_EQ(listing(dir), std::vector<std::string>{"born-ion.pqr"});
}

TEST(CliOutputs, OutputOverTheInputIsRefused) {
  const fs::path dir = fresh_dir("cli_input");
  const std::string mol = copy_molecule(dir);
  const std::string before = read_all(mol);
  std::string err;
  EXPECT_EQ(run_cli("surface " + mol + " -q -o " + (dir / "s.off").string() + " --report " + (dir / "." / "born-ion.pqr").string(), &err), 105) << err;
  EXPECT_NE(err.find("input"), std::string::npos) << err;
  fs::create_symlink("born-ion.pqr", dir / "link.vtp");
  EXPECT_EQ(run_cli("surface " + mol + " -q -o " + (dir / "link.vtp").string(), &err), 105) << err;
  EXPECT_EQ(read_all(mol), before);
}

TEST(CliOutputs, DevicesAndSymlinks) {
  const fs::path dir = fresh_dir("cli_devices");
  const std::string mol = copy_molecule(dir);
  std::string err;
  EXPECT_EQ(run_cli("surface " + mol + " -q -o " + (dir / "s.off").string() + " --report /dev/null", &err), 0) << err;
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "/dev/null was replaced";
  EXPECT_EQ(run_cli("surface " + mol + " -q -o " + (dir / "s.off").string() + " --report /dev/full", &err), 3) << err;
  EXPECT_EQ(run_cli("surface " + mol + " -q -o " + (dir / "s.off").string() + " --report " + dir.string(), &err), 105) << err;
  EXPECT_NE(err.find("is a directory"), std::string::npos) << err;

  fs::create_directories(dir / "real");
  write_all(dir / "real" / "mesh.off", "old");
  fs::create_symlink("real/mesh.off", dir / "link.off");
  EXPECT_EQ(run_cli("surface " + mol + " -q -o " + (dir / "link.off").string(), &err), 0) << err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir / "link.off")));
  EXPECT_EQ(read_all(dir / "real" / "mesh.off").substr(0, 3), "OFF");
  // A link into a folder that does not exist is refused before any work, naming that folder.
  fs::create_symlink("gone/mesh.off", dir / "dangling.off");
  EXPECT_EQ(run_cli("surface " + mol + " -q -o " + (dir / "dangling.off").string(), &err), 3) << err;
  EXPECT_NE(err.find("whose folder"), std::string::npos) << err;
  EXPECT_NE(err.find("gone"), std::string::npos) << err;
}

TEST(CliOutputs, ReportToDevStdoutReachesAPipe) {
  const fs::path dir = fresh_dir("cli_stdout");
  const fs::path piped = dir / "piped.json";
  // --json off: stdout carries the text report after the JSON file's text.
  const std::string command = std::string(SKINMESH_CLI) + " surface " + kMolecules + "born-ion.pqr -q -o " +
                              (dir / "s.off").string() + " --report /dev/stdout | cat > " + piped.string();
  EXPECT_EQ(std::system(command.c_str()), 0);
  EXPECT_NE(read_all(piped).find("\"command\": \"surface\""), std::string::npos) << read_all(piped);
}

TEST(CliOutputs, LostStdoutIsExit3) {
  std::string err;
  EXPECT_EQ(run_cli("info " + kMolecules + "born-ion.pqr --json", &err, "/dev/full"), 3) << err;
  EXPECT_NE(err.find("standard output"), std::string::npos) << err;
}

TEST(CliOutputs, VolumeOnAFullDiskIsExit3AndLeavesNothing) {
  std::string err;
  // A .vtu name linked to /dev/full: the device is written directly and fails; its boundary
  // file, a plain file next to the link, must not appear either.
  const fs::path dev = fresh_dir("cli_dev_full");
  fs::create_symlink("/dev/full", dev / "full.vtu");
  EXPECT_EQ(run_cli("volume " + kMolecules + "born-ion.pqr -q -o " + (dev / "full.vtu").string(), &err), 3) << err;
  EXPECT_EQ(listing(dev), std::vector<std::string>{"full.vtu"});
  const fs::path dir = fresh_dir("cli_full");
  if (!mount_tmpfs(dir, "64k")) GTEST_SKIP() << "cannot mount a tmpfs (needs root)";
  const int code = run_cli("volume " + kMolecules + "born-ion.pqr -q -o " + (dir / "o.vtu").string(), &err);
  const std::vector<std::string> left = listing(dir);
  unmount(dir);
  EXPECT_EQ(code, 3) << err;
  EXPECT_TRUE(left.empty()) << left.front();
}

TEST(CliOptions, UnknownTetgenSwitchIsRefused) {
  const fs::path dir = fresh_dir("cli_switches");
  std::string err;
  EXPECT_EQ(run_cli("volume " + kMolecules + "born-ion.pqr -q -o " + (dir / "o.vtu").string() + " --tetgen-switches 'ZZZ!!'", &err), 105) << err;
  EXPECT_NE(err.find("unknown TetGen switch 'Z'"), std::string::npos) << err;
}

TEST(CliOptions, AnotherBackendsOptionIsRefusedNotIgnored) {
  const fs::path dir = fresh_dir("cli_backend_options");
  std::string err;
  const std::string base = "volume " + kMolecules + "born-ion.pqr -q -o " + (dir / "o.vtu").string();
  EXPECT_EQ(run_cli(base + " --tetgen-switches V", &err), 105) << err;
  EXPECT_NE(err.find("--backend tetgen"), std::string::npos) << err;
  EXPECT_EQ(run_cli(base + " --backend tetgen --gmsh-threads 2", &err), 105) << err;
  EXPECT_NE(err.find("--backend gmsh"), std::string::npos) << err;
  EXPECT_EQ(run_cli(base + " --backend gmsh --no-cgal-exude", &err), 105) << err;
  EXPECT_EQ(run_cli(base + " --backend tetgen --rub-improvement-passes 3", &err), 105) << err;
  EXPECT_TRUE(listing(dir).empty());
  EXPECT_EQ(run_cli(base + " --backend tetgen --tetgen-switches V", &err), 0) << err;
}

TEST(CliOptions, SizesThatCannotFinishAreRefusedUnlessForced) {
  const fs::path dir = fresh_dir("cli_size");
  std::string err;
  EXPECT_EQ(run_cli("surface " + kMolecules + "born-ion.pqr -q -o " + (dir / "s.off").string() +
                        " --epsilon 0.001 --gamma 0.000999", &err), 105) << err;
  EXPECT_NE(err.find("samples"), std::string::npos) << err;
  EXPECT_NE(err.find("--force"), std::string::npos) << err;
  EXPECT_EQ(run_cli("volume " + kMolecules + "2lzt.pqr -q -o " + (dir / "v.vtu").string() + " --max-volume 0.001", &err), 105) << err;
  EXPECT_NE(err.find("tets"), std::string::npos) << err;
  EXPECT_TRUE(listing(dir).empty());
}

// Blocks cut one to three axes; other counts, and widths below what the skin needs, are refused
// with what is allowed, before anything is written.
TEST(CliOptions, BlockOptionsOutOfRangeAreRefused) {
  const fs::path dir = fresh_dir("cli_blocks");
  std::string err;
  const std::string base = "surface " + kMolecules + "2lzt.pqr -q -o " + (dir / "s.off").string();
  EXPECT_EQ(run_cli(base + " --block-axes 4", &err), 105) << err;
  EXPECT_NE(err.find("--block-axes"), std::string::npos) << err;
  EXPECT_NE(err.find("1 to 3"), std::string::npos) << err;
  EXPECT_EQ(run_cli(base + " --block-axes 0", &err), 105) << err;
  EXPECT_EQ(run_cli(base + " --block-width 3", &err), 105) << err;
  EXPECT_NE(err.find("below the"), std::string::npos) << err;
  EXPECT_TRUE(listing(dir).empty());
}
