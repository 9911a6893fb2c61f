// Tests of the molecule readers (skinmesh_io): the shared molecules read with the atom counts
// counted independently of the readers, the untidy real-world variants, and each kind of bad
// input rejected with an InputError that names the file and the line.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <typeinfo>
#include <vector>

#include "skinmesh/io/molecule.hpp"
#include "skinmesh/io/read_molecule.hpp"
#include "test_scratch.hpp"

namespace io = skinmesh::io;
namespace fs = std::filesystem;

namespace {

std::string shared_molecule(const std::string& name) {
  return std::string(SKINMESH_SHARED_DIR) + "/data/molecules/" + name;
}

std::string fixture(const std::string& name) { return std::string(SKINMESH_TEST_DATA) + "/io/" + name; }

using skinmesh_test::scratch_dir;

std::string write_file(const std::string& name, const std::string& bytes) {
  fs::path path = scratch_dir() / name;
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  return path.string();
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::size_t count_if_radius(const io::Molecule& m, bool (*test)(double)) {
  return static_cast<std::size_t>(std::count_if(m.radii.begin(), m.radii.end(), test));
}

// Every array of the molecule has one entry per atom (charges: one per atom or none).
void expect_consistent(const io::Molecule& m) {
  const std::size_t n = m.size();
  EXPECT_EQ(m.radii.size(), n);
  EXPECT_TRUE(m.charges.empty() || m.charges.size() == n);
  EXPECT_EQ(m.atom_names.size(), n);
  EXPECT_EQ(m.elements.size(), n);
  EXPECT_EQ(m.residue_names.size(), n);
  EXPECT_EQ(m.residue_numbers.size(), n);
  EXPECT_EQ(m.chains.size(), n);
}

void expect_radii_in_range(const io::Molecule& m) {
  for (std::size_t i = 0; i < m.size(); ++i) {
    ASSERT_TRUE(m.radii[i] >= 0.0 && m.radii[i] <= 10.0) << m.source << " atom " << i << " radius " << m.radii[i];
    for (double c : m.positions[i]) ASSERT_TRUE(std::isfinite(c)) << m.source << " atom " << i;
  }
}

// read_molecule(path) must throw InputError whose file() is path, whose line() is line and
// whose message starts "path:line: " ("path: " for line 0) and contains fragment.
void expect_input_error(const std::string& path, std::size_t line, const std::string& fragment,
                        const io::ReadOptions& options = {}) {
  try {
    io::Molecule m = io::read_molecule(path, options);
    ADD_FAILURE() << path << ": read " << m.size() << " atoms instead of throwing InputError";
  } catch (const io::InputError& error) {
    std::string what = error.what();
    EXPECT_EQ(error.file(), path);
    EXPECT_EQ(error.line(), line) << what;
    std::string prefix = line > 0 ? path + ":" + std::to_string(line) + ": " : path + ": ";
    EXPECT_EQ(what.rfind(prefix, 0), 0u) << "message does not start with '" << prefix << "': " << what;
    EXPECT_TRUE(contains(what, fragment)) << "'" << fragment << "' missing from: " << what;
  } catch (const std::exception& error) {
    ADD_FAILURE() << path << ": threw a " << typeid(error).name() << " instead of InputError: " << error.what();
  }
}

// ---------------------------------------------------------------------------------------------
// The shared molecules. Expected counts were made without the readers:
//   PQR:  tr -d '\r' < F | awk '/^(ATOM|HETATM)/{n++} END{print n}'   (and $NF == 0 for radius 0)
//   PDB:  awk '/^(ATOM  |HETATM)/ && substr($0,18,3) != "HOH"' F | wc -l
//   gz:   zcat F | awk ...  as above; .xyzr.gz: zcat F | wc -l
// None of these files has two atoms at the same coordinates (checked with awk), so no atom
// is merged and the counts are those of the files.
// ---------------------------------------------------------------------------------------------

struct SharedFile {
  const char* name;
  std::size_t atoms;
  std::size_t zero_radius;
};

class SharedMolecules : public ::testing::TestWithParam<SharedFile> {};

TEST_P(SharedMolecules, ReadsWithTheCountedAtomsAndSaneRadii) {
  const SharedFile& file = GetParam();
  io::Molecule m = io::read_molecule(shared_molecule(file.name));
  EXPECT_EQ(m.size(), file.atoms);
  EXPECT_EQ(count_if_radius(m, [](double r) { return r == 0.0; }), file.zero_radius);
  EXPECT_EQ(m.duplicates_merged, 0u);
  expect_consistent(m);
  expect_radii_in_range(m);
}

INSTANTIATE_TEST_SUITE_P(
    Io, SharedMolecules,
    ::testing::Values(SharedFile{"born-ion.pqr", 1, 0}, SharedFile{"gly.pqr", 29, 0},
                      // CRLF line ends; 134 hydrogens of radius 0
                      SharedFile{"membrane-helix.pqr", 317, 134},
                      SharedFile{"pept.pdb", 107, 0},
                      // 1631 ATOM/HETATM records of which 80 are HOH
                      SharedFile{"1hpv.pdb", 1551, 0},
                      // 658 hydrogens of radius 0 (valid, kept)
                      SharedFile{"2lzt.pqr", 1960, 658},
                      // whitespace-separated, no chain id
                      SharedFile{"1a63.pqr", 2065, 0}, SharedFile{"achbp.pqr", 16090, 0},
                      SharedFile{"actin-dimer.pqr", 11754, 0},
                      // large/: counts as in SOURCES.md, re-counted with zcat | awk
                      SharedFile{"large/1oel_assembly1.xyzr.gz", 53858, 0},
                      SharedFile{"large/1f2n_assembly1.xyzr.gz", 271860, 0},
                      SharedFile{"large/4yvs_assembly1.xyzr.gz", 317160, 0},
                      SharedFile{"large/1ihm_assembly1.xyzr.gz", 677040, 0},
                      SharedFile{"large/1f2n.cif.gz", 4531, 0}, SharedFile{"large/1OEL.pdb.gz", 26929, 0},
                      SharedFile{"large/1IHM.pdb.gz", 11284, 0}, SharedFile{"large/1M4X.pdb.gz", 9693, 0},
                      SharedFile{"large/3J6R.pdb.gz", 17214, 0}, SharedFile{"large/4YVS.cif.gz", 26430, 0},
                      SharedFile{"large/1xnr_16S_biotite.cif.gz", 43833, 0}),
    [](const ::testing::TestParamInfo<SharedFile>& param_info) {
      std::string name = param_info.param.name;
      for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return name;
    });

TEST(Io, Pqr2lztKeepsItsChargesAndFirstAtom) {
  io::Molecule m = io::read_molecule(shared_molecule("2lzt.pqr"));
  EXPECT_EQ(m.format, "pqr");
  ASSERT_EQ(m.charges.size(), m.size());
  // ATOM      1  N   LYS     1       2.967   4.770  13.995 -0.3200 2.0000
  EXPECT_DOUBLE_EQ(m.positions[0][0], 2.967);
  EXPECT_DOUBLE_EQ(m.positions[0][1], 4.770);
  EXPECT_DOUBLE_EQ(m.positions[0][2], 13.995);
  EXPECT_DOUBLE_EQ(m.charges[0], -0.32);
  EXPECT_DOUBLE_EQ(m.radii[0], 2.0);
  EXPECT_EQ(m.atom_names[0], "N");
  EXPECT_EQ(m.residue_names[0], "LYS");
  EXPECT_EQ(m.residue_numbers[0], 1);
  EXPECT_EQ(m.chains[0], "");
}

TEST(Io, PqrWhitespaceWithoutChain1a63) {
  io::Molecule m = io::read_molecule(shared_molecule("1a63.pqr"));
  // ATOM  5 N      MET    1   -6.40600   5.46900  -3.25900 -0.30000 1.85000
  EXPECT_EQ(m.atom_names[0], "N");
  EXPECT_EQ(m.residue_names[0], "MET");
  EXPECT_EQ(m.residue_numbers[0], 1);
  EXPECT_EQ(m.chains[0], "");
  EXPECT_DOUBLE_EQ(m.positions[0][0], -6.406);
  EXPECT_DOUBLE_EQ(m.charges[0], -0.3);
  EXPECT_DOUBLE_EQ(m.radii[0], 1.85);
}

TEST(Io, PqrCrlfMembraneHelixLastAtom) {
  io::Molecule m = io::read_molecule(shared_molecule("membrane-helix.pqr"));
  // Last line: ATOM    317  HA3 GLY    27      -1.461   2.763 -15.489  0.0000 0.0000\r
  EXPECT_EQ(m.atom_names.back(), "HA3");
  EXPECT_EQ(m.residue_numbers.back(), 27);
  EXPECT_DOUBLE_EQ(m.positions.back()[2], -15.489);
  EXPECT_DOUBLE_EQ(m.radii.back(), 0.0);
}

TEST(Io, PdbGetsBondiRadiiAndElements) {
  io::Molecule m = io::read_molecule(shared_molecule("pept.pdb"));
  EXPECT_EQ(m.format, "pdb");
  EXPECT_TRUE(m.charges.empty());
  // ATOM      1  N   ASP E   1       4.868 -17.809  25.188  1.00 34.37      E    N
  EXPECT_EQ(m.elements[0], "N");
  EXPECT_EQ(m.chains[0], "E");
  EXPECT_EQ(m.residue_names[0], "ASP");
  EXPECT_DOUBLE_EQ(m.radii[0], 1.55);
  EXPECT_DOUBLE_EQ(m.positions[0][1], -17.809);
  EXPECT_DOUBLE_EQ(m.radii[1], 1.70);  // CA: carbon
}

TEST(Io, Pdb1hpvWithoutElementColumnsAndWaters) {
  // 1hpv.pdb has no element columns (columns 73-80 hold "1HPV" and a serial): elements come
  // from the atom names, so every atom must get a Bondi radius, none the fallback.
  io::Molecule m = io::read_molecule(shared_molecule("1hpv.pdb"));
  EXPECT_EQ(m.radii_defaulted, 0u);
  EXPECT_EQ(m.waters_dropped, 80u);
  io::ReadOptions keep;
  keep.keep_water = true;
  EXPECT_EQ(io::read_molecule(shared_molecule("1hpv.pdb"), keep).size(), 1631u);
}

TEST(Io, MmcifGzWithWaterAndCalcium) {
  // 1f2n: 4,730 atom sites, 199 of them water; 3 calcium ions, an element Bondi does not list.
  io::Molecule m = io::read_molecule(shared_molecule("large/1f2n.cif.gz"));
  EXPECT_EQ(m.format, "mmcif");
  EXPECT_EQ(m.waters_dropped, 4730u - 4531u);
  EXPECT_EQ(m.radii_defaulted, 3u);
  EXPECT_TRUE(std::any_of(m.warnings.begin(), m.warnings.end(),
                          [](const std::string& w) { return contains(w, "Ca: 3"); }));
  io::ReadOptions keep;
  keep.keep_water = true;
  EXPECT_EQ(io::read_molecule(shared_molecule("large/1f2n.cif.gz"), keep).size(), 4730u);
}

TEST(Io, PdbGzKeepsWaterOnRequest1oel) {
  io::ReadOptions keep;
  keep.keep_water = true;
  // 26,929 protein atoms + 149 HOH (SOURCES.md; zcat | awk)
  EXPECT_EQ(io::read_molecule(shared_molecule("large/1OEL.pdb.gz"), keep).size(), 27078u);
}

TEST(Io, HydrogensKeptInRealFiles) {
  // Counted with awk on the element columns: 3J6R has 5,748 H, the 1XNR rRNA 16,207 H.
  io::Molecule pdb = io::read_molecule(shared_molecule("large/3J6R.pdb.gz"));
  EXPECT_EQ(std::count(pdb.elements.begin(), pdb.elements.end(), "H"), 5748);
  EXPECT_EQ(count_if_radius(pdb, [](double r) { return r == 1.20; }), 5748u);
  io::Molecule cif = io::read_molecule(shared_molecule("large/1xnr_16S_biotite.cif.gz"));
  EXPECT_EQ(std::count(cif.elements.begin(), cif.elements.end(), "H"), 16207);
}

TEST(Io, XyzrGzFirstAtom) {
  io::Molecule m = io::read_molecule(shared_molecule("large/1oel_assembly1.xyzr.gz"));
  EXPECT_EQ(m.format, "xyzr");
  // First line: -28.921 20.364 -25.310 1.55
  EXPECT_DOUBLE_EQ(m.positions[0][0], -28.921);
  EXPECT_DOUBLE_EQ(m.positions[0][2], -25.310);
  EXPECT_DOUBLE_EQ(m.radii[0], 1.55);
  EXPECT_TRUE(m.charges.empty());
  expect_consistent(m);
}

// The largest shared file: 1,032,840 atoms (also zcat | wc -l). Read once, with a generous time bound so that an
// O(n^2) duplicate search (minutes) fails while a loaded machine does not.
TEST(Io, MillionAtomXyzrGzIsFast) {
  auto start = std::chrono::steady_clock::now();
  io::Molecule m = io::read_molecule(shared_molecule("large/3j6r_assembly1.xyzr.gz"));
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(m.size(), 1032840u);
  EXPECT_LT(seconds, 10.0);
  std::printf("[ info     ] 3j6r_assembly1.xyzr.gz: %zu atoms read in %.2f s\n", m.size(), seconds);
}

// ---------------------------------------------------------------------------------------------
// Untidy but valid input
// ---------------------------------------------------------------------------------------------

TEST(Io, PqrWithChainIdsAndGluedFields) {
  io::Molecule m = io::read_molecule(fixture("chain.pqr"));
  ASSERT_EQ(m.size(), 5u);
  EXPECT_EQ(m.chains[0], "A");
  EXPECT_EQ(m.residue_names[0], "LYS");
  EXPECT_EQ(m.residue_numbers[0], 1);
  // "GLY B1000": chain glued to the residue number
  EXPECT_EQ(m.chains[2], "B");
  EXPECT_EQ(m.residue_numbers[2], 1000);
  // "-10.123-100.456-200.789": coordinates glued together
  EXPECT_DOUBLE_EQ(m.positions[3][0], -10.123);
  EXPECT_DOUBLE_EQ(m.positions[3][1], -100.456);
  EXPECT_DOUBLE_EQ(m.positions[3][2], -200.789);
  EXPECT_EQ(m.residue_numbers[3], 1000);
  // "HETATM100000": record glued to the serial
  EXPECT_EQ(m.atom_names[4], "CA");
  EXPECT_EQ(m.chains[4], "C");
  EXPECT_DOUBLE_EQ(m.charges[4], 2.0);
  EXPECT_DOUBLE_EQ(m.radii[4], 1.0);
}

TEST(Io, PqrWhitespaceWithoutChainId) {
  io::Molecule m = io::read_molecule(fixture("no_chain.pqr"));
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m.chains[0], "");
  EXPECT_EQ(m.atom_names[1], "HT1");
  EXPECT_DOUBLE_EQ(m.positions[1][1], 5.76716);  // tab-separated
  EXPECT_DOUBLE_EQ(m.charges[1], 0.33);          // "+0.33000"
  EXPECT_EQ(m.residue_numbers[2], 52);           // "52A": insertion code
  EXPECT_DOUBLE_EQ(m.radii[2], 2.275);
}

TEST(Io, CrlfLineEndsInEveryFormat) {
  std::string pqr = write_file("crlf.pqr",
                               "REMARK   1 CRLF\r\n"
                               "ATOM      1  N   GLY     1       1.000   2.000   3.000 -0.3000 1.5000\r\n"
                               "ATOM      2  CA  GLY     1       4.000   5.000   6.000  0.3000 0.0000\r\n"
                               "END\r\n");
  io::Molecule m = io::read_molecule(pqr);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_DOUBLE_EQ(m.radii[0], 1.5);
  EXPECT_DOUBLE_EQ(m.radii[1], 0.0);

  std::string xyzr = write_file("crlf.xyzr", "# comment\r\n1 2 3 1.5\r\n\r\n4 5 6 1.25\r\n");
  io::Molecule x = io::read_molecule(xyzr);
  ASSERT_EQ(x.size(), 2u);
  EXPECT_DOUBLE_EQ(x.radii[1], 1.25);

  std::string pdb = write_file(
      "crlf.pdb",
      "ATOM      1  N   GLY A   1       1.000   2.000   3.000  1.00 20.00           N\r\n"
      "ATOM      2  CA  GLY A   1       4.000   5.000   6.000  1.00 20.00           C\r\n"
      "END\r\n");
  io::Molecule p = io::read_molecule(pdb);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.elements[1], "C");
  EXPECT_DOUBLE_EQ(p.radii[1], 1.70);
}

TEST(Io, XyzrCommentsBlankLinesAndExponents) {
  io::Molecule m = io::read_molecule(fixture("comments.xyzr"));
  ASSERT_EQ(m.size(), 3u);
  EXPECT_DOUBLE_EQ(m.radii[0], 1.5);  // trailing "# first atom" ignored
  EXPECT_DOUBLE_EQ(m.positions[1][0], 3.0);
  EXPECT_DOUBLE_EQ(m.positions[2][0], -10.0);  // "-1e1"
  EXPECT_DOUBLE_EQ(m.positions[2][1], 2.5);    // "2.5E+0"
  EXPECT_DOUBLE_EQ(m.radii[2], 0.0);
  EXPECT_EQ(m.atom_names[0], "");
}

TEST(Io, WatersDroppedByDefaultAndKeptOnRequest) {
  io::ReadOptions keep;
  keep.keep_water = true;
  // water.pdb: ALA N, CA; HOH O; HOH O H1 H2; WAT O; DOD O
  io::Molecule pdb = io::read_molecule(fixture("water.pdb"));
  EXPECT_EQ(pdb.size(), 2u);
  EXPECT_EQ(pdb.waters_dropped, 6u);
  EXPECT_FALSE(pdb.warnings.empty());
  EXPECT_EQ(io::read_molecule(fixture("water.pdb"), keep).size(), 8u);
  // water.pqr: ALA N, CA; TIP3 OH2 H1 H2; SOL OW; WAT O
  io::Molecule pqr = io::read_molecule(fixture("water.pqr"));
  EXPECT_EQ(pqr.size(), 2u);
  EXPECT_EQ(pqr.waters_dropped, 5u);
  EXPECT_EQ(io::read_molecule(fixture("water.pqr"), keep).size(), 7u);
  // small.cif: 3 ALA atoms and 1 HOH
  EXPECT_EQ(io::read_molecule(fixture("small.cif")).size(), 3u);
  EXPECT_EQ(io::read_molecule(fixture("small.cif"), keep).size(), 4u);
}

TEST(Io, FirstAltlocOfEachResidueKept) {
  io::Molecule m = io::read_molecule(fixture("altloc.pdb"));
  // Kept: serials 1-5, 7, 9-11 (SER A of the SER/THR microheterogeneity), 16-17 (GLY: B is
  // its first altloc). Skipped: 6, 8, 12-15, 18.
  ASSERT_EQ(m.size(), 11u);
  EXPECT_EQ(m.altlocs_skipped, 7u);
  EXPECT_DOUBLE_EQ(m.positions[4][1], 1.5);   // CB A, not CB B at -1.5
  EXPECT_DOUBLE_EQ(m.positions[5][1], 3.0);   // OG A
  EXPECT_EQ(std::count(m.residue_names.begin(), m.residue_names.end(), "THR"), 0);
  EXPECT_EQ(m.residue_names[10], "GLY");
  EXPECT_DOUBLE_EQ(m.positions[10][1], 0.0);  // CA B, not CA C at 0.5
  EXPECT_FALSE(m.warnings.empty());
}

TEST(Io, HydrogensKeptWithBondiRadius) {
  io::Molecule m = io::read_molecule(fixture("hydrogens.pdb"));
  ASSERT_EQ(m.size(), 7u);
  // H, HA2 with element columns, "1HA" (old naming, no element column) from its name
  for (std::size_t i = 4; i < 7; ++i) {
    EXPECT_EQ(m.elements[i], "H") << m.atom_names[i];
    EXPECT_DOUBLE_EQ(m.radii[i], 1.20) << m.atom_names[i];
  }
  EXPECT_DOUBLE_EQ(m.radii[3], 1.52);  // O
}

TEST(Io, ElementsWithoutBondiRadiusGetTheFallback) {
  io::Molecule m = io::read_molecule(fixture("elements.pdb"));
  ASSERT_EQ(m.size(), 6u);
  EXPECT_DOUBLE_EQ(m.radii[0], 1.39);  // Zn
  EXPECT_DOUBLE_EQ(m.radii[1], 1.75);  // Cl
  EXPECT_DOUBLE_EQ(m.radii[2], 1.80);  // S
  EXPECT_DOUBLE_EQ(m.radii[3], 1.80);  // Ca: not in Bondi's table
  EXPECT_DOUBLE_EQ(m.radii[5], 1.80);  // Fe: not in Bondi's table
  EXPECT_EQ(m.radii_defaulted, 3u);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_TRUE(contains(m.warnings[0], "Ca: 2")) << m.warnings[0];
  EXPECT_TRUE(contains(m.warnings[0], "Fe: 1")) << m.warnings[0];
}

TEST(Io, BondiTable) {
  EXPECT_DOUBLE_EQ(io::bondi_radius("H"), 1.20);
  EXPECT_DOUBLE_EQ(io::bondi_radius("C"), 1.70);
  EXPECT_DOUBLE_EQ(io::bondi_radius("N"), 1.55);
  EXPECT_DOUBLE_EQ(io::bondi_radius("O"), 1.52);
  EXPECT_DOUBLE_EQ(io::bondi_radius("F"), 1.47);
  EXPECT_DOUBLE_EQ(io::bondi_radius("P"), 1.80);
  EXPECT_DOUBLE_EQ(io::bondi_radius("S"), 1.80);
  EXPECT_DOUBLE_EQ(io::bondi_radius("Cl"), 1.75);
  EXPECT_DOUBLE_EQ(io::bondi_radius("CL"), 1.75);
  EXPECT_DOUBLE_EQ(io::bondi_radius(" se "), 1.90);
  EXPECT_DOUBLE_EQ(io::bondi_radius("Na"), 2.27);
  EXPECT_DOUBLE_EQ(io::bondi_radius("Ca"), 1.8);  // default fallback
  EXPECT_DOUBLE_EQ(io::bondi_radius("Fe", 2.0), 2.0);
  EXPECT_DOUBLE_EQ(io::bondi_radius("", 2.5), 2.5);
}

TEST(Io, MultiModelPdb) {
  io::Molecule first = io::read_molecule(fixture("multi_model.pdb"));
  EXPECT_EQ(first.size(), 3u);
  EXPECT_DOUBLE_EQ(first.positions[0][0], 0.0);
  io::ReadOptions second_model;
  second_model.model = 2;
  io::Molecule second = io::read_molecule(fixture("multi_model.pdb"), second_model);
  EXPECT_EQ(second.size(), 4u);
  EXPECT_DOUBLE_EQ(second.positions[0][0], 10.0);
  io::ReadOptions third;
  third.model = 3;
  expect_input_error(fixture("multi_model.pdb"), 0, "model 3 requested, but the file has 2 models", third);
  io::ReadOptions zeroth;
  zeroth.model = 0;
  expect_input_error(fixture("multi_model.pdb"), 0, "numbered from 1", zeroth);
}

TEST(Io, MultiModelPqrAndSingleModelFormats) {
  EXPECT_EQ(io::read_molecule(fixture("multi_model.pqr")).size(), 1u);
  io::ReadOptions second;
  second.model = 2;
  io::Molecule m = io::read_molecule(fixture("multi_model.pqr"), second);
  EXPECT_EQ(m.size(), 2u);
  EXPECT_DOUBLE_EQ(m.positions[0][0], 10.0);
  // Files without MODEL records have model 1 only.
  expect_input_error(fixture("water.pqr"), 0, "has 1 model", second);
  expect_input_error(fixture("comments.xyzr"), 0, "has 1 model", second);
}

TEST(Io, DuplicateAtomsMerged) {
  io::Molecule m = io::read_molecule(fixture("duplicates.xyzr"));
  // Atoms 2 and 6 duplicate atom 1 and atom 4 duplicates atom 3: the first is kept, with the
  // larger radius of those merged into it.
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m.duplicates_merged, 3u);
  EXPECT_DOUBLE_EQ(m.radii[0], 1.7);
  EXPECT_DOUBLE_EQ(m.radii[1], 1.5);
  EXPECT_DOUBLE_EQ(m.radii[2], 1.0);
  EXPECT_DOUBLE_EQ(m.positions[1][0], 3.0);
  expect_consistent(m);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_TRUE(contains(m.warnings[0], "merged 3 duplicate atoms")) << m.warnings[0];

  io::ReadOptions off;
  off.duplicate_tolerance = 0;
  EXPECT_EQ(io::read_molecule(fixture("duplicates.xyzr"), off).size(), 6u);
  // With 3.5 A, x = 3 merges into x = 0; x = 6 is 3 A from the merged atom only, so it stays.
  io::ReadOptions coarse;
  coarse.duplicate_tolerance = 3.5;
  EXPECT_EQ(io::read_molecule(fixture("duplicates.xyzr"), coarse).size(), 2u);
}

TEST(Io, DuplicateSearchMatchesBruteForce) {
  // Random atoms plus near-copies placed on and around the spatial hash's cell faces (the
  // cells are 2 A): the hash must find exactly the pairs an all-pairs search finds.
  std::mt19937 random(12345);
  std::uniform_real_distribution<double> box(-20.0, 20.0);
  std::uniform_real_distribution<double> jitter(-0.009, 0.009);
  std::uniform_int_distribution<int> lattice(-10, 10);
  const double tolerance = 0.01;
  std::vector<std::array<double, 3>> atoms;
  for (int i = 0; i < 1500; ++i) atoms.push_back({box(random), box(random), box(random)});
  for (int i = 0; i < 600; ++i) {
    std::array<double, 3> a = {2.0 * lattice(random), 2.0 * lattice(random) + jitter(random), box(random)};
    std::array<double, 3> b = {a[0] + jitter(random), a[1] + jitter(random), a[2] + jitter(random)};
    atoms.push_back(a);
    atoms.push_back(b);
  }
  std::string text;
  char line[128];
  for (const auto& a : atoms) {
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g 1.5\n", a[0], a[1], a[2]);
    text += line;
  }
  // Greedy all-pairs reference: an atom is merged when an earlier kept atom is within tolerance.
  std::vector<std::array<double, 3>> kept;
  for (const auto& a : atoms) {
    bool duplicate = std::any_of(kept.begin(), kept.end(), [&](const std::array<double, 3>& k) {
      double dx = a[0] - k[0], dy = a[1] - k[1], dz = a[2] - k[2];
      return dx * dx + dy * dy + dz * dz < tolerance * tolerance;
    });
    if (!duplicate) kept.push_back(a);
  }
  ASSERT_GT(atoms.size() - kept.size(), 100u);  // the test does exercise merging
  io::ReadOptions options;
  options.duplicate_tolerance = tolerance;
  io::Molecule m = io::read_molecule(write_file("random.xyzr", text), options);
  EXPECT_EQ(m.size(), kept.size());
  EXPECT_EQ(m.duplicates_merged, atoms.size() - kept.size());
  ASSERT_EQ(m.size(), kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) EXPECT_EQ(m.positions[i], kept[i]) << i;
}

TEST(Io, FormatFromNameOrOption) {
  // The extension decides, in any case, through .gz; ReadOptions::format overrides it.
  std::string pqr_text = "ATOM      1  N   LYS     1       2.967   4.770  13.995 -0.3200 2.0000\n";
  EXPECT_EQ(io::read_molecule(write_file("UPPER.PQR", pqr_text)).format, "pqr");
  io::ReadOptions as_pqr;
  as_pqr.format = "pqr";
  EXPECT_EQ(io::read_molecule(fixture("unknown_format.txt"), as_pqr).size(), 1u);
  std::string pdb_text = "ATOM      1  N   GLY A   1       1.000   2.000   3.000  1.00 20.00           N\n";
  EXPECT_EQ(io::read_molecule(write_file("x.ent", pdb_text)).format, "pdb");
  EXPECT_EQ(io::read_molecule(write_file("1abc.pdb1", pdb_text)).format, "pdb");
  io::ReadOptions as_cif;
  as_cif.format = "mmcif";
  EXPECT_EQ(io::read_molecule(fixture("small.cif"), as_cif).format, "mmcif");
  // read_pdb_or_mmcif on an unknown name looks at the content: "data_" means mmCIF.
  fs::copy_file(fixture("small.cif"), scratch_dir() / "small.txt", fs::copy_options::overwrite_existing);
  EXPECT_EQ(io::read_pdb_or_mmcif((scratch_dir() / "small.txt").string()).format, "mmcif");
}

// ---------------------------------------------------------------------------------------------
// Bad input: each kind rejected with file, line and a message a biophysicist can act on
// ---------------------------------------------------------------------------------------------

TEST(IoBadInput, MissingFile) {
  expect_input_error(fixture("does_not_exist.pqr"), 0, "does not exist");
  expect_input_error(fixture("does_not_exist.cif.gz"), 0, "does not exist");
}

TEST(IoBadInput, Directory) {
  fs::path dir = scratch_dir() / "folder.pdb";
  fs::create_directories(dir);
  expect_input_error(dir.string(), 0, "is a directory");
}

TEST(IoBadInput, UnreadableFile) {
  std::string path = write_file("unreadable.xyzr", "1 2 3 1.5\n");
  fs::permissions(path, fs::perms::none);
  if (std::ifstream(path).good()) {
    fs::permissions(path, fs::perms::owner_all);
    GTEST_SKIP() << "running as root: permissions do not stop reading";
  }
  expect_input_error(path, 0, "cannot open the file: Permission denied");
  fs::permissions(path, fs::perms::owner_all);
}

TEST(IoBadInput, GemmiLineNumberPastTheEndNamesNoLine) {
  // gemmi counts this long line of high bytes as several and blames line 4 of a 2-line file.
  const std::string path = write_file("long_line.pdb", "HEADER    " + std::string(300, '\xbf') +
                                                          "\nANISOU    1  N   ALA A   1      2406   1982   1614   "
                                                          "198   5171  -5147       N\n");
  try {
    skinmesh::io::read_molecule(path);
    FAIL() << "no error";
  } catch (const skinmesh::io::InputError& e) {
    EXPECT_LE(e.line(), 3u) << e.what();
    EXPECT_EQ(std::string(e.what()).find("line 4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ANISOU"), std::string::npos) << e.what();
  }
}

TEST(IoBadInput, UnknownFormat) {
  expect_input_error(fixture("unknown_format.txt"), 0, "unknown molecule format '.txt'");
  io::ReadOptions bad;
  bad.format = "mol2";
  expect_input_error(fixture("water.pqr"), 0, "unknown molecule format 'mol2'", bad);
}

TEST(IoBadInput, GarbledLines) {
  expect_input_error(fixture("garbled_coordinate.pqr"), 4, "y coordinate 'abc' is not a number");
  expect_input_error(fixture("missing_field.pqr"), 1, "the line has 9 fields, too few numbers after the residue name for 'resnum x y z charge radius': is the radius (or the charge) missing?");
  expect_input_error(fixture("garbled_coordinate.pdb"), 4, "x coordinate 'ab.cde' in columns 31-38 is not a number");
  expect_input_error(fixture("short_line.pdb"), 2, "line too short");
  expect_input_error(fixture("garbled_line.xyzr"), 4, "expected 4 numbers 'x y z r', found 3 fields");
  expect_input_error(fixture("garbled_number.xyzr"), 2, "z coordinate '6.O' is not a number");
  expect_input_error(fixture("extra_column.xyzr"), 2, "found 6 fields");
}

TEST(IoBadInput, GemmiParseErrorNamesFileAndLine) {
  // The quote opened on line 26 is never closed; gemmi's message is kept.
  expect_input_error(fixture("broken.cif"), 26, "cannot read the mmCIF file: " + fixture("broken.cif") + ":26:");
  // An ANISOU record on line 2 that follows no atom.
  expect_input_error(fixture("broken.pdb"), 2, "cannot read the PDB file: Problem in line 2");
}

TEST(IoBadInput, TruncatedGzip) {
  // The first 30 bytes of a gzipped 3-line file: the data stop within line 2.
  expect_input_error(fixture("truncated.xyzr.gz"), 2, "truncated or corrupt");
}

TEST(IoBadInput, NoAtoms) {
  expect_input_error(fixture("no_atoms.pqr"), 0, "no atoms found");
  expect_input_error(fixture("empty.pqr"), 0, "no atoms found");
  expect_input_error(fixture("no_atoms.xyzr"), 0, "no atoms found");
  expect_input_error(fixture("no_atoms.pdb"), 0, "no atoms found");
  expect_input_error(fixture("only_water.pqr"), 0, "all 3 atoms are waters");
}

TEST(IoBadInput, NonFiniteValues) {
  expect_input_error(fixture("nan_coordinate.pqr"), 3, "x coordinate nan is not a finite number for atom C GLY 3");
  expect_input_error(fixture("inf_radius.pqr"), 2, "radius inf is not a finite number for atom CA GLY 3");
  expect_input_error(fixture("nan_coordinate.xyzr"), 3, "y coordinate nan is not a finite number for atom 2");
  expect_input_error(fixture("nan_coordinate.pdb"), 3, "z coordinate nan is not a finite number for atom CA ALA A 1");
  // mmCIF: "?" for Cartn_x; the line is not known, the atom serial names it.
  expect_input_error(fixture("nan_coordinate.cif"), 0, "Cartn_x is missing or not a number for atom serial 2 (CA ALA A 1)");
}

TEST(IoBadInput, NegativeRadius) {
  try {
    io::read_molecule(fixture("negative_radius.pqr"));
    FAIL() << "negative radius accepted";
  } catch (const io::InputError& error) {
    EXPECT_EQ(std::string(error.what()), fixture("negative_radius.pqr") + ":5: negative radius -1.2 for atom CA GLY 3");
  }
  expect_input_error(fixture("negative_radius.xyzr"), 2, "negative radius -0.5 for atom 2");
}

TEST(IoBadInput, RadiusAboveMaximum) {
  expect_input_error(fixture("huge_radius.pqr"), 2, "radius 12.5 for atom CA GLY 3 is larger than the maximum 10 A");
  io::ReadOptions generous;
  generous.max_radius = 20;
  EXPECT_EQ(io::read_molecule(fixture("huge_radius.pqr"), generous).size(), 2u);
}

}  // namespace
