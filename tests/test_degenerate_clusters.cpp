// Degenerate atom sets: heavily overlapping balls make the mixed complex full of nearly flat,
// nearly cospherical simplices (zig-zags of decimal coordinates are nearly coplanar in binary),
// and the mesh must still be what the paper promises: closed, edge- and vertex-manifold,
// consistently oriented, one piece per shell, with the genera adding up to the skin's b1.
//  - a property test over random small clusters from a seeded generator (zig-zags, lattices,
//    near-coincident centres, decimal grids, planar rings, heavy overlap; random radii and
//    probes);
//  - every input that failed before the exact constructions of the skin model (holes, non-manifold
//    edges, runaway fronts), kept in tests/data/degenerate/ (first line "# probe P", then x y z r);
//  - the precision bound on coordinates (kMaxExtentRatio): inside it two atoms mesh however far
//    apart, beyond it the model refuses them at once.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/surface_quality.hpp"
#include "skinmesh/surface/topology.hpp"

using skinmesh::surface::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Cluster {
  std::string kind;
  std::vector<Vec3> centres;
  std::vector<double> radii;
  double probe = 1.4;

  void add(const Vec3& c, double r) {
    centres.push_back(c);
    radii.push_back(r);
  }
  std::string text() const {
    std::ostringstream out;
    out.precision(17);
    out << kind << ", probe " << probe << ":\n";
    for (std::size_t i = 0; i < centres.size(); ++i)
      out << "  " << centres[i].x() << " " << centres[i].y() << " " << centres[i].z() << " " << radii[i] << "\n";
    return out.str();
  }
};

// Rounded to a multiple of 1/10^digits: decimal coordinates, inexact in binary.
double decimal(double x, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(x * scale) / scale;
}

Cluster make_cluster(std::mt19937_64& gen, int kind) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto u = [&] { return unit(gen); };
  const auto radius = [&] { return 0.4 + 1.6 * u(); };
  const auto pick = [&](int n) { return static_cast<int>(gen() % static_cast<unsigned>(n)); };
  Cluster c;
  c.probe = u() < 0.5 ? 1.4 : (u() < 0.5 ? 0.0 : 2.0 * u());
  const int n = 2 + pick(7);
  switch (kind) {
    case 0: {  // zig-zag: each step the same, sideways offsets alternating
      c.kind = "zig-zag";
      const double dx = decimal(u(), 1) + 0.1, dy = decimal(u(), 1), dz = decimal(u(), 1), r = radius();
      const bool same = u() < 0.5;
      for (int i = 0; i < n; ++i) c.add(Vec3(dx * i, (i % 2) * dy + (i % 3 == 2 ? dy : 0.0), dz * i), same ? r : radius());
      break;
    }
    case 1: {  // lattice points of a 3 x 3 x 3 grid, repeats allowed
      c.kind = "lattice";
      const double h = 0.3 + decimal(1.2 * u(), 1), r = radius();
      const bool same = u() < 0.6;
      for (int i = 0; i < n; ++i) c.add(Vec3(h * pick(3), h * pick(3), h * pick(3)), same ? r : radius());
      break;
    }
    case 2: {  // near-coincident centres, 1e-3 to 1e-9 A apart, equal or nearly equal radii
      c.kind = "near-coincident";
      const Vec3 base(u(), u(), u());
      const double r = radius();
      for (int i = 0; i < n; ++i) {
        Vec3 d = Vec3(u() - 0.5, u() - 0.5, u() - 0.5) * std::pow(10.0, -3.0 - 6.0 * u());
        if (i % 3 == 0) d = 0.8 * Vec3(u(), u(), u());
        c.add(base + d, u() < 0.5 ? r : r * (1.0 + 1e-6 * u()));
      }
      break;
    }
    case 3: {  // random points on a 0.1 A grid in a small box: many nearly coplanar quadruples
      c.kind = "decimal grid";
      const double box = 0.3 + 2.0 * u();
      for (int i = 0; i < n + 2; ++i) c.add(Vec3(decimal(box * u(), 1), decimal(box * u(), 1), decimal(box * u(), 1)), radius());
      break;
    }
    case 4: {  // a long zig-zag of small atoms
      c.kind = "long zig-zag";
      const int m = 6 + pick(10);
      const double r = 0.1 + 0.8 * u();
      const double dx = decimal(0.8 * u(), 1) + 0.1, dy = decimal(0.6 * u(), 1), dz = decimal(0.6 * u(), 1);
      for (int i = 0; i < m; ++i) c.add(Vec3(dx * i, (i % 2) * dy, dz * i + (i % 2) * dy * 0.5), r);
      break;
    }
    case 5: {  // a planar ring (aromatic-like) in decimal coordinates, maybe an atom on its axis
      c.kind = "ring";
      const int m = 4 + pick(5);
      const double big_r = 0.5 + 1.5 * u(), r = radius();
      for (int i = 0; i < m; ++i) {
        const double a = 2.0 * kPi * i / m;
        c.add(Vec3(decimal(big_r * std::cos(a), 2), decimal(big_r * std::sin(a), 2), 0.1 * pick(2)), r);
      }
      if (u() < 0.5) c.add(Vec3(0, 0, 0), radius());
      break;
    }
    case 6: {  // cube corners (cospherical), some doubled 1e-8 to 1e-14 A away
      c.kind = "cube with twins";
      const double h = 0.5 + u(), r = radius();
      for (int i = 0; i < n; ++i) {
        const Vec3 p(h * (i & 1), h * ((i >> 1) & 1), h * ((i >> 2) & 1));
        c.add(p, r);
        if (u() < 0.5) c.add(p + Vec3(u(), u(), u()) * std::pow(10.0, -8.0 - 6.0 * u()), r);
      }
      break;
    }
    default: {  // heavy overlap: random centres in a box smaller than the radii
      c.kind = "heavy overlap";
      const double box = 0.2 + 2.0 * u();
      for (int i = 0; i < n; ++i) c.add(Vec3(box * u(), box * u(), box * u()), radius());
    }
  }
  return c;
}
constexpr int kKinds = 8;

// What is wrong with the mesh of the cluster; empty when it is a closed, manifold, oriented
// mesh with one piece per shell and the skin's topology.
std::string mesh_failures(const Cluster& c) {
  using namespace skinmesh::surface;
  SkinParameters sp;
  sp.probe = c.probe;
  const SkinModel skin(c.centres, c.radii, sp);
  const SkinTopology topology = compute_topology(skin);
  RubParameters rp;
  rp.max_insertions = 200000;  // a runaway front throws instead of eating the memory
  const RubResult result = rub_mesh(skin, topology, rp);
  const SurfaceQuality q = surface_quality(result.mesh);
  std::ostringstream out;
  if (q.shells.size() != topology.shells.size())
    out << " " << q.shells.size() << " shells meshed, the skin has " << topology.shells.size() << ";";
  int genus = 0;
  bool all_closed = true;
  for (const ShellQuality& s : q.shells) {
    const MeshTopologyFigures& t = s.topology;
    if (t.closed && t.edge_manifold && t.vertex_manifold && t.consistently_oriented && t.components == 1 && t.genus) {
      genus += *t.genus;
      continue;
    }
    all_closed = false;
    out << " shell " << s.shell << ": " << t.triangles << " triangles, " << t.boundary_edges << " boundary edges, "
        << t.non_manifold_edges << " non-manifold edges, " << t.non_manifold_vertices << " non-manifold vertices, "
        << t.misoriented_edges << " misoriented edges, " << t.components << " pieces;";
  }
  if (all_closed && genus != topology.b1) out << " total genus " << genus << ", skin b1 " << topology.b1 << ";";
  if (q.degenerate_triangles) out << " " << q.degenerate_triangles << " degenerate triangles;";
  for (const std::string& w : result.warnings) out << " warning: " << w << ";";
  return out.str();
}

TEST(DegenerateClusters, RandomClustersMeshClosedManifoldWithTheSkinsTopology) {
  // About 11 ms a case on the 2-core machine: 4000 cases in about 45 s.
  constexpr int kCases = 4000;
  std::mt19937_64 gen(20261217);
  int failed = 0;
  for (int i = 0; i < kCases; ++i) {
    const Cluster c = make_cluster(gen, i % kKinds);
    std::string failures;
    try {
      failures = mesh_failures(c);
    } catch (const std::exception& e) {
      failures = std::string(" threw: ") + e.what();
    }
    if (!failures.empty()) {
      ++failed;
      ADD_FAILURE() << "case " << i << ":" << failures << "\n" << c.text();
    }
  }
  EXPECT_EQ(failed, 0) << "of " << kCases << " clusters";
}

// Every input that failed before (tests/data/degenerate/NAME.xyzr).
Cluster read_cluster(const std::string& name) {
  const std::string path = std::string(SKINMESH_TEST_DATA) + "/degenerate/" + name + ".xyzr";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  Cluster c;
  c.kind = name;
  std::string hash, word;
  if (!(in >> hash >> word >> c.probe) || hash != "#" || word != "probe") throw std::runtime_error(path + ": no probe line");
  double x, y, z, r;
  while (in >> x >> y >> z >> r) c.add(Vec3(x, y, z), r);
  if (c.centres.empty()) throw std::runtime_error(path + ": no atoms");
  return c;
}

class DegenerateRegression : public ::testing::TestWithParam<std::string> {};

TEST_P(DegenerateRegression, MeshesClosedManifoldWithTheSkinsTopology) {
  const Cluster c = read_cluster(GetParam());
  EXPECT_EQ(mesh_failures(c), "") << c.text();
}

// Inputs that gave holes, non-manifold edges or a runaway front (the "1_*" ones, seed 1 of an
// earlier generator of these same kinds) before the skin model's exact constructions.
INSTANTIATE_TEST_SUITE_P(
    FailedBefore, DegenerateRegression,
    ::testing::Values("five_atom_zigzag", "1_0_zigzag", "1_108_zigzag", "1_116_zigzag", "1_128_zigzag", "1_156_zigzag",
                      "1_160_zigzag", "1_164_zigzag", "1_176_zigzag", "1_192_zigzag", "1_204_zigzag", "1_208_zigzag",
                      "1_20_zigzag", "1_212_zigzag", "1_220_zigzag", "1_232_zigzag", "1_236_zigzag", "1_240_zigzag",
                      "1_244_zigzag", "1_248_zigzag", "1_256_zigzag", "1_260_zigzag", "1_268_zigzag", "1_292_zigzag",
                      "1_296_zigzag", "1_304_zigzag", "1_308_zigzag", "1_312_zigzag", "1_320_zigzag", "1_332_zigzag",
                      "1_344_zigzag", "1_352_zigzag", "1_356_zigzag", "1_360_zigzag", "1_364_zigzag", "1_368_zigzag",
                      "1_384_zigzag", "1_396_zigzag", "1_40_zigzag", "1_4_zigzag", "1_60_zigzag", "1_64_zigzag",
                      "1_76_zigzag", "1_88_zigzag", "1_8_zigzag", "1_92_zigzag", "1_96_zigzag"),
    [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

// Far coordinates: two atoms of radius 1 (smallest patch radius 2.4 A with the 1.4 A probe, so
// the bound is 2.4e6 A) at distance d along x, or both near x = d.
TEST(FarCoordinates, InsideTheBoundTwoAtomsMeshHoweverFarApart) {
  using namespace skinmesh::surface;
  for (const double d : {1e5, 1e6, 2e6}) {
    SCOPED_TRACE(d);
    Cluster apart;
    apart.kind = "two atoms apart";
    apart.add(Vec3(0, 0, 0), 1.0);
    apart.add(Vec3(d, 0, 0), 1.0);
    EXPECT_EQ(mesh_failures(apart), "");
    Cluster offset;
    offset.kind = "two atoms far from the origin";
    offset.add(Vec3(d, 0, 0), 1.0);
    offset.add(Vec3(d + 1.5, 0.3, 0.2), 1.0);
    EXPECT_EQ(mesh_failures(offset), "");
  }
  // Apart along the diagonal: the solvent lattice of the scaffold was once scanned over the
  // balls' whole box, (1e6 / 2.4)^3 points here, which never finished.
  Cluster diagonal;
  diagonal.kind = "two atoms apart along the diagonal";
  diagonal.add(Vec3(0, 0, 0), 1.0);
  diagonal.add(Vec3(1e6, 1e6, 1e6), 1.0);
  EXPECT_EQ(mesh_failures(diagonal), "");
}

TEST(FarCoordinates, BeyondTheBoundTheModelRefusesAtOnce) {
  using namespace skinmesh::surface;
  for (const double d : {2.5e6, 1e7, 1e10, 1e100, 1e308}) {
    SCOPED_TRACE(d);
    const std::vector<Vec3> apart = {Vec3(0, 0, 0), Vec3(d, 0, 0)};
    const std::vector<Vec3> offset = {Vec3(0, -d, 0), Vec3(1.5, -d, 0)};
    for (const auto* centres : {&apart, &offset}) {
      try {
        SkinModel skin(*centres, {1.0, 1.0});
        ADD_FAILURE() << "no error for atoms at " << d << " A";
      } catch (const std::invalid_argument& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("precision bound"), std::string::npos) << what;
        // Only a molecule that fits the bound when centred is told to move: the bound is 2.4e6 A
        // here, so the pair 2.5e6 A apart would fit about the origin.
        const bool movable = centres == &offset || d < 4e6;
        EXPECT_EQ(what.find("nearer the origin") != std::string::npos, movable) << what;
        EXPECT_EQ(what.find("too far apart") != std::string::npos, !movable) << what;
      }
    }
  }
  // Radii whose weight overflows are refused too.
  EXPECT_THROW(SkinModel({Vec3(0, 0, 0)}, {1e200}), std::invalid_argument);
}

}  // namespace
