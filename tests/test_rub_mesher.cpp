// Tests of the RUB skin mesher (surface/rub_mesher.hpp) against what the paper promises
// (../shared/papers/rub-skin-meshing.md) and against independent oracles:
//  - combinatorics: closed, edge- and vertex-manifold, consistently oriented, one connected
//    component per shell, Euler characteristic per shell as the skin's Betti numbers say;
//  - geometry: no self-intersections (CGAL PMP), normals out of the body (signed volumes and
//    vertex normals), every vertex on the skin, every gamma-ball empty, every triangle restricted
//    Delaunay (checked on a fresh CGAL Delaunay triangulation of the vertices), the minimum angle
//    bound arcsin(gamma (1 - eps) / (2 eps));
//  - accuracy: a single atom against the exact sphere, and molecules against CGAL's skin mesher;
//  - behaviour: determinism, parameter validation, degenerate inputs (run in a forked child so a
//    hang becomes a failure instead of a stuck suite);
//  - the checks themselves: each one fails on a mesh broken on purpose (RubMesherChecks).
// Per-molecule figures are printed on stdout for the reports. RubMesherProbe0 (lysozyme with
// probe 0: 64 shells, about 600,000 triangles) takes about two minutes on its own; the rest about
// half a minute. Leave it out with --gtest_filter=-RubMesherProbe0.*.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/rub_checks.hpp"

using namespace skinmesh::test;
using skinmesh::surface::CellId;
using skinmesh::surface::compute_topology;
using skinmesh::surface::rub_mesh;
using skinmesh::surface::SampleDelaunay;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;

// =============================================================================================
// Shared molecules at the defaults: every property, and the figures the reports quote.

class RubMesherMolecule : public ::testing::TestWithParam<const char*> {};

TEST_P(RubMesherMolecule, ClosedManifoldRestrictedDelaunayWithAngleBound) {
  const std::string file = GetParam();
  const Atoms atoms = load_molecule(file);
  const RubParameters rp;
  const Meshed m = mesh_atoms(atoms, default_skin(), rp);
  CheckOptions opt;
  opt.full_restricted_delaunay = m.result.mesh.vertices.size() <= 20000;
  const Summary s = check_mesh(m.skin, m.topo, m.result.mesh, rp, file, opt);
  expect_no_warnings(m, file);
  print_row(file, atoms.centers.size(), m, s);
}

INSTANTIATE_TEST_SUITE_P(SharedMolecules, RubMesherMolecule,
                         ::testing::Values("born-ion.pqr", "gly.pqr", "membrane-helix.pqr", "pept.pdb", "1hpv.pdb",
                                           "2lzt.pqr", "1a63.pqr"),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                           std::string n = param_info.param;
                           n = n.substr(0, n.find('.'));
                           for (char& c : n) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return n;
                         });

// =============================================================================================
// Synthetic cases with known topology.

TEST(RubMesherSynthetic, OneAtom) {
  Atoms atoms;
  atoms.add(Vec3(1.0, 2.0, -3.0), 1.6);
  const RubParameters rp;
  for (double probe : {1.4, 0.0}) {
    const Meshed m = mesh_atoms(atoms, SkinParameters{probe, kShrink}, rp);
    const Summary s = check_mesh(m.skin, m.topo, m.result.mesh, rp, "one atom probe " + std::to_string(probe),
                                 CheckOptions{true, true});
    EXPECT_EQ(m.topo.b0, 1);
    EXPECT_EQ(s.analysis.euler(), 2);
    expect_no_warnings(m, "one atom");
    print_row("one atom probe " + std::to_string(probe).substr(0, 3), 1, m, s);
  }
}

TEST(RubMesherSynthetic, TwoAtomsOverlappingAndApart) {
  const RubParameters rp;
  for (double distance : {3.0, 12.0}) {
    Atoms atoms;
    atoms.add(Vec3(0, 0, 0), 1.5);
    atoms.add(Vec3(distance, 0.3, -0.2), 1.8);
    const Meshed m = mesh_atoms(atoms, default_skin(), rp);
    const std::string name = "two atoms " + std::to_string(distance).substr(0, 4) + " A apart";
    const Summary s = check_mesh(m.skin, m.topo, m.result.mesh, rp, name, CheckOptions{true, true});
    const std::size_t expected_shells = distance < 5.0 ? 1u : 2u;
    EXPECT_EQ(s.shells_with_triangles, expected_shells);
    EXPECT_EQ(s.analysis.euler(), 2 * static_cast<int>(expected_shells));
    expect_no_warnings(m, name);
    print_row(name, 2, m, s);
  }
}

TEST(RubMesherSynthetic, RingHasGenusOne) {
  // 16 atoms of radius 1.3 on a circle of radius 6, probe 0: neighbours 2.34 A apart, skin balls
  // of radius 1.84 overlap; consecutive triples have circumradius about 6: a solid torus.
  const Atoms atoms = ring_of_atoms(16, 6.0, 1.3);
  const RubParameters rp;
  const Meshed m = mesh_atoms(atoms, SkinParameters{0.0, kShrink}, rp);
  ASSERT_EQ(m.topo.b0, 1);
  ASSERT_EQ(m.topo.b1, 1) << "test configuration is not a torus";
  ASSERT_EQ(m.topo.b2, 0);
  const Summary s = check_mesh(m.skin, m.topo, m.result.mesh, rp, "ring", CheckOptions{true, true});
  EXPECT_EQ(s.shells_with_triangles, 1u);
  EXPECT_EQ(s.analysis.euler(), 0) << "a torus has Euler characteristic 0";
  expect_no_warnings(m, "ring");
  print_row("ring (genus 1)", atoms.centers.size(), m, s);
}

TEST(RubMesherSynthetic, HollowShellHasCavity) {
  // 200 atoms of radius 1.5 about 2 A apart on a sphere of radius 8, probe 0: the alpha complex
  // closes the sphere (triangle circumradii ~1.2 < 2.12) and leaves its inside empty.
  const Atoms atoms = hollow_sphere_of_atoms(200, 8.0, 1.5);
  const RubParameters rp;
  const Meshed m = mesh_atoms(atoms, SkinParameters{0.0, kShrink}, rp);
  ASSERT_EQ(m.topo.b0, 1);
  ASSERT_EQ(m.topo.b1, 0);
  ASSERT_EQ(m.topo.b2, 1) << "test configuration has no cavity";
  const Summary s = check_mesh(m.skin, m.topo, m.result.mesh, rp, "hollow shell", CheckOptions{false, true});
  EXPECT_EQ(s.shells_with_triangles, 2u);
  EXPECT_EQ(s.analysis.euler(), 4);
  expect_no_warnings(m, "hollow shell");
  // The cavity shell lies inside the outer one and has the smaller (negative) volume.
  for (std::size_t sh = 0; sh < m.topo.shells.size(); ++sh) {
    double radius_sum = 0;
    std::size_t n = 0;
    for (std::size_t v = 0; v < m.result.mesh.vertices.size(); ++v) {
      if (m.result.mesh.vertex_shell[v] != static_cast<int>(sh)) continue;
      radius_sum += m.result.mesh.vertices[v].norm();
      ++n;
    }
    ASSERT_GT(n, 0u);
    if (m.topo.shells[sh].cavity) {
      EXPECT_LT(radius_sum / n, 8.0) << "cavity shell not inside the sphere of atoms";
    } else {
      EXPECT_GT(radius_sum / n, 8.0) << "outer shell not outside the sphere of atoms";
    }
  }
  print_row("hollow shell (cavity)", atoms.centers.size(), m, s);
}

// =============================================================================================
// Accuracy: one atom against the exact sphere.

TEST(RubMesherAccuracy, OneAtomSphereAtDefaults) {
  Atoms atoms;
  atoms.add(Vec3(1.0, 2.0, -3.0), 1.6);
  const Meshed m = mesh_atoms(atoms, default_skin());
  const double r = std::sqrt(kShrink) * std::sqrt(2.0) * (1.6 + kProbe);
  const Analysis a = analyse(m.result.mesh.vertices, m.result.mesh.triangles);
  const double area = 4.0 * kPi * r * r, volume = 4.0 / 3.0 * kPi * r * r * r;
  const double area_err = (a.area - area) / area, volume_err = (a.signed_volume - volume) / volume;
  std::cout << "one atom, sphere radius " << r << ": area " << a.area << " vs " << area << " (" << 100 * area_err
            << " %), volume " << a.signed_volume << " vs " << volume << " (" << 100 * volume_err << " %), "
            << m.result.mesh.vertices.size() << " vertices\n";
  EXPECT_LT(std::abs(area_err), 0.01) << "area off by " << 100 * area_err << " %";
  // Flat triangles inscribed in the sphere lose volume: with vertices gamma rho apart (empty
  // gamma-balls) about 3 mean sagittas per radius, measured 1.34 % at epsilon 0.18 / gamma 0.15
  // and below 1 % from epsilon 0.12 on (0.65 %). The bound here is what the defaults achieve,
  // with a margin; curved output (volume --order 2) is the way to the exact volume.
  EXPECT_LT(std::abs(volume_err), 0.015) << "volume off by " << 100 * volume_err << " %";
  RubParameters finer;
  finer.epsilon = 0.12;
  finer.gamma = 0.1;
  const Meshed mf = mesh_atoms(atoms, default_skin(), finer);
  const Analysis af = analyse(mf.result.mesh.vertices, mf.result.mesh.triangles);
  EXPECT_LT(std::abs(af.area - area) / area, 0.01);
  EXPECT_LT(std::abs(af.signed_volume - volume) / volume, 0.01) << "volume at epsilon 0.12 off by "
                                                                << 100 * (af.signed_volume - volume) / volume << " %";
}

TEST(RubMesherAccuracy, OneAtomConvergesAsEpsilonShrinks) {
  Atoms atoms;
  atoms.add(Vec3(1.0, 2.0, -3.0), 1.6);
  const double r = std::sqrt(kShrink) * std::sqrt(2.0) * (1.6 + kProbe);
  const double area = 4.0 * kPi * r * r, volume = 4.0 / 3.0 * kPi * r * r * r;
  double last_area_err = HUGE_VAL, last_volume_err = HUGE_VAL;
  for (double eps : {0.18, 0.12, 0.08}) {
    RubParameters rp;
    rp.epsilon = eps;
    rp.gamma = eps / (1.0 + eps) * 0.98;
    const Meshed m = mesh_atoms(atoms, default_skin(), rp);
    const Summary s = check_mesh(m.skin, m.topo, m.result.mesh, rp, "one atom eps " + std::to_string(eps),
                                 CheckOptions{false, false});
    const double area_err = std::abs(s.analysis.area - area) / area;
    const double volume_err = std::abs(s.analysis.signed_volume - volume) / volume;
    std::cout << "one atom eps " << eps << " gamma " << rp.gamma << ": " << m.result.mesh.vertices.size()
              << " vertices, area error " << 100 * area_err << " %, volume error " << 100 * volume_err
              << " %, min angle " << s.analysis.min_angle_deg << "\n";
    EXPECT_LT(area_err, last_area_err) << "area error did not decrease at eps " << eps;
    EXPECT_LT(volume_err, last_volume_err) << "volume error did not decrease at eps " << eps;
    last_area_err = area_err;
    last_volume_err = volume_err;
  }
}

// =============================================================================================
// Accuracy and topology against CGAL's skin mesher (marching tetrahedra + 2 subdivisions).

struct CgalCase {
  const char* file;
  double probe;
};

class RubMesherVsCgal : public ::testing::TestWithParam<CgalCase> {};

TEST_P(RubMesherVsCgal, AreaVolumeAndShellsAgree) {
  const std::string file = GetParam().file;
  const double probe = GetParam().probe;
  const Atoms atoms = load_molecule(file);
  const Meshed m = mesh_atoms(atoms, SkinParameters{probe, kShrink});
  const bool pad = atoms.centers.size() < 4;
  const CgalMesh cgal = cgal_skin_mesh(m.skin, 2, pad);
  const Analysis ours = analyse(m.result.mesh.vertices, m.result.mesh.triangles);
  const Analysis theirs = analyse(cgal.vertices, cgal.triangles);
  ASSERT_EQ(theirs.open_or_nonmanifold_edges, 0u) << "CGAL's mesh is not closed: no oracle";
  // CGAL's orientation convention is its own; compare enclosed volumes.
  const double their_volume = std::abs(theirs.signed_volume);
  const double area_err = (ours.area - theirs.area) / theirs.area;
  const double volume_err = (ours.signed_volume - their_volume) / their_volume;
  std::vector<int> our_chi, their_chi;
  for (const Component& c : ours.components) our_chi.push_back(c.euler());
  for (const Component& c : theirs.components) their_chi.push_back(c.euler());
  std::cout << file << " probe " << probe << ": ours area " << ours.area << " volume " << ours.signed_volume << " ("
            << m.result.mesh.triangles.size() << " triangles); CGAL area " << theirs.area << " volume " << their_volume
            << " (" << cgal.triangles.size() << " triangles, " << cgal.seconds << " s" << (pad ? ", padded" : "")
            << "): area " << 100 * area_err << " %, volume " << 100 * volume_err << " %; components "
            << ours.components.size() << " vs " << theirs.components.size() << "\n";
  EXPECT_LT(std::abs(area_err), 0.01) << "area differs from CGAL's by " << 100 * area_err << " %";
  EXPECT_LT(std::abs(volume_err), 0.01) << "volume differs from CGAL's by " << 100 * volume_err << " %";
  EXPECT_EQ(ours.components.size(), theirs.components.size()) << "number of shells";
  EXPECT_EQ(sorted_list(our_chi), sorted_list(their_chi)) << "Euler characteristics of the shells";
}

// Probe 0 gives shells with handles and voids, so the shell and Euler comparison is not
// trivially one sphere each.
INSTANTIATE_TEST_SUITE_P(SmallMolecules, RubMesherVsCgal,
                         ::testing::Values(CgalCase{"born-ion.pqr", kProbe}, CgalCase{"gly.pqr", kProbe},
                                           CgalCase{"pept.pdb", kProbe}, CgalCase{"membrane-helix.pqr", kProbe},
                                           CgalCase{"gly.pqr", 0.0}, CgalCase{"pept.pdb", 0.0},
                                           CgalCase{"membrane-helix.pqr", 0.0}),
                         [](const ::testing::TestParamInfo<CgalCase>& param_info) {
                           std::string n = param_info.param.file;
                           n = n.substr(0, n.find('.')) + (param_info.param.probe > 0 ? "" : "_probe0");
                           for (char& c : n) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return n;
                         });

// =============================================================================================
// Probe 0 on lysozyme: 63 voids down to about 1 A^3, each its own closed shell. Slow (minutes
// at the time of writing): a separate test so CI can filter it (--gtest_filter=-*Probe0*).

TEST(RubMesherProbe0, LysozymeEveryVoidIsAClosedShell) {
  const Atoms atoms = load_molecule("2lzt.pqr");
  const RubParameters rp;
  const Meshed m = mesh_atoms(atoms, SkinParameters{0.0, kShrink}, rp);
  ASSERT_EQ(m.topo.shells.size(), 64u);
  const Summary s = check_mesh(m.skin, m.topo, m.result.mesh, rp, "2lzt probe 0");
  EXPECT_EQ(s.shells_with_triangles, 64u);
  EXPECT_EQ(s.analysis.euler(), 106);
  expect_no_warnings(m, "2lzt probe 0");
  // The smallest voids: each is one component of its own (checked in check_mesh); print them.
  std::vector<std::pair<double, int>> voids;
  for (std::size_t sh = 0; sh < m.topo.shells.size(); ++sh) {
    if (!m.topo.shells[sh].cavity) continue;
    double volume = 0;
    int triangles = 0;
    for (std::size_t t = 0; t < m.result.mesh.triangles.size(); ++t) {
      if (m.result.mesh.triangle_shell[t] != static_cast<int>(sh)) continue;
      const Triangle& tri = m.result.mesh.triangles[t];
      const Vec3& o = m.topo.shells[sh].seed;
      volume += (m.result.mesh.vertices[tri[0]] - o)
                    .dot((m.result.mesh.vertices[tri[1]] - o).cross(m.result.mesh.vertices[tri[2]] - o)) /
                6.0;
      ++triangles;
    }
    voids.emplace_back(-volume, triangles);
  }
  std::sort(voids.begin(), voids.end());
  std::cout << "2lzt probe 0: " << voids.size() << " voids, smallest volumes (A^3 / triangles):";
  for (std::size_t i = 0; i < voids.size() && i < 5; ++i) std::cout << " " << voids[i].first << "/" << voids[i].second;
  std::cout << "\n";
  print_row("2lzt probe 0", atoms.centers.size(), m, s);
}

// =============================================================================================
// The checks themselves: each must fail on a mesh broken in the way it guards against. The
// failures check_mesh reports are intercepted and their messages searched.

namespace {

std::string failures_of(const std::function<void()>& run) {
  ::testing::TestPartResultArray results;
  {
    const ::testing::ScopedFakeTestPartResultReporter reporter(
        ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &results);
    run();
  }
  std::string all;
  for (int i = 0; i < results.size(); ++i) all += std::string(results.GetTestPartResult(i).message()) + "\n";
  return all;
}

}  // namespace

TEST(RubMesherChecks, EachCheckFailsOnABrokenMesh) {
  Atoms one;
  const Vec3 centre(1.0, 2.0, -3.0);
  one.add(centre, 1.6);
  const double radius = std::sqrt(kShrink) * std::sqrt(2.0) * (1.6 + kProbe);
  const RubParameters rp;
  const Meshed m = mesh_atoms(one, default_skin(), rp);
  const SurfaceMesh& good = m.result.mesh;
  auto on_sphere = [&](const Vec3& x) { return Vec3(centre + radius * (x - centre).normalized()); };
  auto failures = [&](const SurfaceMesh& mesh, bool full = true) {
    return failures_of([&] { check_mesh(m.skin, m.topo, mesh, rp, "broken", CheckOptions{full, false}); });
  };
  struct Case {
    std::string what;
    SurfaceMesh mesh;
    std::vector<std::string> expected;  // substrings of the failure messages
  };
  std::vector<Case> cases;
  {
    Case c{"one triangle removed", good, {"edges not shared by exactly two triangles",
                                          "restricted Delaunay facets missing from the mesh",
                                          "total Euler characteristic"}};
    c.mesh.triangles.pop_back();
    c.mesh.triangle_shell.pop_back();
    cases.push_back(c);
  }
  {
    Case c{"one triangle flipped", good, {"edges traversed the same way", "disagrees with a vertex's skin normal"}};
    std::swap(c.mesh.triangles[0][1], c.mesh.triangles[0][2]);
    cases.push_back(c);
  }
  {
    Case c{"all triangles flipped", good, {"oriented into the body"}};
    for (Triangle& t : c.mesh.triangles) std::swap(t[1], t[2]);
    cases.push_back(c);
  }
  {
    Case c{"a vertex 3e-7 A off the skin", good, {"farther than 1e-9 A from the skin"}};
    c.mesh.vertices[0] = centre + (radius + 3e-7) * (c.mesh.vertices[0] - centre).normalized();
    cases.push_back(c);
  }
  {
    Case c{"a gamma-ball three times too large", good, {"inside each other's gamma-ball"}};
    c.mesh.local_length_scale[0] *= 3.0;
    cases.push_back(c);
  }
  {
    // Flip the edge shared by triangle 0 and its neighbour across edge (t0[0], t0[1]).
    Case c{"one edge flipped", good, {"not Delaunay facets"}};
    const Triangle t0 = c.mesh.triangles[0];
    for (std::size_t t = 1; t < c.mesh.triangles.size(); ++t) {
      const Triangle& u = c.mesh.triangles[t];
      for (int k = 0; k < 3; ++k) {
        if (u[k] == t0[1] && u[(k + 1) % 3] == t0[0]) {
          const int a = t0[0], b = t0[1], cc = t0[2], d = u[(k + 2) % 3];
          c.mesh.triangles[0] = {cc, a, d};
          c.mesh.triangles[t] = {cc, d, b};
        }
      }
    }
    cases.push_back(c);
  }
  {
    // A vertex slid along the sphere most of the way to a neighbour: short edges, small angles.
    Case c{"a vertex slid next to its neighbour", good, {"minimum angle", "inside each other's gamma-ball"}};
    const Triangle t0 = c.mesh.triangles[0];
    c.mesh.vertices[t0[0]] = on_sphere(c.mesh.vertices[t0[0]] + 0.9 * (c.mesh.vertices[t0[1]] - c.mesh.vertices[t0[0]]));
    c.mesh.normals[t0[0]] = (c.mesh.vertices[t0[0]] - centre).normalized();
    cases.push_back(c);
  }
  {
    // A vertex pushed through the body to the far side: its fan pierces the other triangles.
    Case c{"a vertex pushed through the sphere", good, {"self-intersecting triangle pairs"}};
    c.mesh.vertices[0] = centre - 1.2 * radius * (c.mesh.vertices[0] - centre).normalized();
    cases.push_back(c);
  }
  {
    // Two shells' triangles labelled as one.
    Atoms two;
    two.add(Vec3(0, 0, 0), 1.5);
    two.add(Vec3(12, 0, 0), 1.5);
    const Meshed mm = mesh_atoms(two, default_skin(), rp);
    SurfaceMesh merged = mm.result.mesh;
    std::fill(merged.vertex_shell.begin(), merged.vertex_shell.end(), 0);
    std::fill(merged.triangle_shell.begin(), merged.triangle_shell.end(), 0);
    const std::string got = failures_of(
        [&] { check_mesh(mm.skin, mm.topo, merged, rp, "merged shells", CheckOptions{false, false}); });
    EXPECT_NE(got.find("connected components of triangles"), std::string::npos) << got;
    EXPECT_NE(got.find("shells with triangles vs b0 + b2"), std::string::npos) << got;
  }

  EXPECT_EQ(failures(good), "") << "the unbroken mesh must pass";
  for (const Case& c : cases) {
    const std::string got = failures(c.mesh);
    for (const std::string& e : c.expected) {
      EXPECT_NE(got.find(e), std::string::npos) << c.what << ": no failure mentioning '" << e << "'; got:\n" << got;
    }
  }
}

// =============================================================================================
// Determinism.


TEST(RubMesherBehaviour, DeterministicBitIdentical) {
  for (const char* file : {"pept.pdb", "gly.pqr"}) {
    const Atoms atoms = load_molecule(file);
    // The mesher alone: one model and topology meshed twice.
    const SkinModel skin(atoms.centers, atoms.radii, default_skin());
    const SkinTopology topo = compute_topology(skin);
    const RubResult first = rub_mesh(skin, topo);
    expect_same_mesh(first, rub_mesh(skin, topo), std::string(file) + ": same model meshed twice");
    // The whole pipeline again: model and topology rebuilt from the same atoms.
    const SkinModel skin2(atoms.centers, atoms.radii, default_skin());
    const SkinTopology topo2 = compute_topology(skin2);
    ASSERT_EQ(topo.shells.size(), topo2.shells.size());
    for (std::size_t i = 0; i < topo.shells.size(); ++i) {
      EXPECT_EQ(std::memcmp(topo.shells[i].seed.data(), topo2.shells[i].seed.data(), sizeof(double) * 3), 0)
          << file << ": rebuilt topology has a different seed for shell " << i << ": "
          << topo.shells[i].seed.transpose() << " vs " << topo2.shells[i].seed.transpose();
    }
    expect_same_mesh(first, rub_mesh(skin2, topo2), std::string(file) + ": model and topology rebuilt");
  }
}

// Not handing the triangulation out changes nothing of the mesh.
TEST(RubMesherBehaviour, WithoutRetainedTriangulationTheMeshIsTheSame) {
  const Atoms atoms = load_molecule("pept.pdb");
  const SkinModel skin(atoms.centers, atoms.radii, default_skin());
  const SkinTopology topo = compute_topology(skin);
  const RubResult kept = rub_mesh(skin, topo);
  RubParameters surface_only;
  surface_only.retain_triangulation = false;
  const RubResult alone = rub_mesh(skin, topo, surface_only);
  ASSERT_EQ(kept.mesh.vertices.size(), alone.mesh.vertices.size());
  EXPECT_EQ(std::memcmp(kept.mesh.vertices.data(), alone.mesh.vertices.data(), kept.mesh.vertices.size() * sizeof(Vec3)), 0);
  EXPECT_TRUE(kept.mesh.triangles == alone.mesh.triangles);
  EXPECT_TRUE(kept.mesh.triangle_shell == alone.mesh.triangle_shell);
  EXPECT_FALSE(kept.delaunay.tetrahedra.empty());
  EXPECT_TRUE(alone.delaunay.tetrahedra.empty());
  EXPECT_TRUE(alone.delaunay.far_points.empty());
}

// =============================================================================================
// Scaffold: the atom centres the mesher puts into its triangulation first.

// They change no decision: with the scaffold dropped mid-run (a clearance no sample can keep,
// so the very first sample trips it) the mesher starts over and gives exactly the mesh of a run
// without scaffold.
TEST(RubMesherScaffold, DroppedScaffoldGivesTheMeshWithout) {
  const Atoms atoms = load_molecule("pept.pdb");
  const SkinModel skin(atoms.centers, atoms.radii, default_skin());
  const SkinTopology topo = compute_topology(skin);
  RubParameters off;
  off.scaffold = false;
  const RubResult without = rub_mesh(skin, topo, off);
  EXPECT_EQ(without.stats.scaffold_points, 0u);
  EXPECT_TRUE(without.delaunay.scaffold_points.empty());
  RubParameters strict;
  strict.scaffold_clearance = 2.0;  // a sample on atom i's own patch is r_i = rho from its centre
  const RubResult dropped = rub_mesh(skin, topo, strict);
  EXPECT_TRUE(dropped.stats.scaffold_dropped);
  expect_same_mesh(without, dropped, "scaffold dropped vs no scaffold");
  const RubResult with = rub_mesh(skin, topo);
  EXPECT_FALSE(with.stats.scaffold_dropped);
  EXPECT_GT(with.stats.scaffold_points, atoms.centers.size() / 2);
  EXPECT_TRUE(with.warnings.empty());
}

// Both ways the mesh passes every check of the shared-molecule test (closed, manifold, oriented,
// on the skin, empty gamma-balls, exactly the restricted Delaunay triangulation of its vertices).
TEST(RubMesherScaffold, WithoutScaffoldTheMeshPassesEveryCheck) {
  for (const char* file : {"gly.pqr", "membrane-helix.pqr"}) {
    const Atoms atoms = load_molecule(file);
    RubParameters rp;
    rp.scaffold = false;
    const Meshed m = mesh_atoms(atoms, default_skin(), rp);
    CheckOptions opt;
    opt.full_restricted_delaunay = true;
    const Summary s = check_mesh(m.skin, m.topo, m.result.mesh, rp, std::string(file) + " without scaffold", opt);
    expect_no_warnings(m, file);
    print_row(std::string(file) + " (no scaffold)", atoms.centers.size(), m, s);
  }
}

// The solvent scaffold is every point of the lattice (spacing: the largest sphere-patch radius
// r, from the balls' box less 1.7 r) between 0.7 r and 1.7 r outside every skin ball: a brute
// force over the whole box finds the same points.
TEST(RubMesherScaffold, SolventPointsAreTheWholeLatticeBand) {
  const Atoms atoms = load_molecule("2lzt.pqr");
  const Meshed m = mesh_atoms(atoms, default_skin());
  const SkinModel& skin = m.skin;
  ASSERT_FALSE(m.result.stats.scaffold_dropped);
  double r = 0;
  for (std::size_t b = 0; b < skin.num_balls(); ++b) r = std::max(r, std::sqrt(0.5) * skin.ball_radius(b));
  const double near = 0.7 * r, far = near + r;
  const auto box = skin.bounding_box();
  const Vec3 lo = box[0] - Vec3::Constant(far);
  const auto gap = [&](const Vec3& q) {
    double g = HUGE_VAL;
    for (std::size_t b = 0; b < skin.num_balls(); ++b) g = std::min(g, (skin.ball_center(b) - q).norm() - skin.ball_radius(b));
    return g;
  };
  std::set<std::array<double, 3>> expected, got;
  const Vec3 count = ((box[1] + Vec3::Constant(far) - lo) / r).array().floor();
  for (int i = 0; i <= static_cast<int>(count.x()); ++i)
    for (int j = 0; j <= static_cast<int>(count.y()); ++j)
      for (int k = 0; k <= static_cast<int>(count.z()); ++k) {
        const Vec3 q = lo + r * Vec3(i, j, k);
        const double g = gap(q);
        if (g >= near && g <= far) expected.insert({q.x(), q.y(), q.z()});
      }
  for (const Vec3& q : m.result.delaunay.scaffold_points)
    if (gap(q) > 0) got.insert({q.x(), q.y(), q.z()});
  EXPECT_GT(expected.size(), 500u);
  EXPECT_EQ(got, expected);
}

// The retained triangulation is Delaunay over samples, scaffold and far points (every circumsphere
// empty of all of them), positively oriented, tiles the far points' cube (volumes add up, every
// face shared by two tetrahedra but the cube's own), holds every mesh triangle as a face, and
// its scaffold points are atom centres or solvent points.
TEST(RubMesherScaffold, RetainedTriangulationIsDelaunayAndHoldsTheMesh) {
  const Atoms atoms = load_molecule("gly.pqr");
  const Meshed m = mesh_atoms(atoms, default_skin());
  const SurfaceMesh& mesh = m.result.mesh;
  const SampleDelaunay& d = m.result.delaunay;
  ASSERT_FALSE(m.result.stats.scaffold_dropped);
  ASSERT_EQ(d.scaffold_points.size(), m.result.stats.scaffold_points);
  ASSERT_GT(d.scaffold_points.size(), 0u);
  // Each scaffold point is an atom centre or lies in the solvent, clear of every skin ball.
  std::size_t centres = 0, solvent = 0;
  for (const Vec3& q : d.scaffold_points) {
    double nearest = HUGE_VAL, gap = HUGE_VAL;
    for (std::size_t b = 0; b < m.skin.num_balls(); ++b) {
      nearest = std::min(nearest, (m.skin.ball_center(b) - q).norm());
      gap = std::min(gap, (m.skin.ball_center(b) - q).norm() - m.skin.ball_radius(b));
    }
    if (nearest == 0.0) ++centres;
    else if (gap > 0.5) ++solvent;
    else ADD_FAILURE() << "scaffold point " << q.transpose() << " is neither an atom centre nor in the solvent";
  }
  EXPECT_GT(centres, 0u);
  EXPECT_GT(solvent, 0u);
  std::vector<K::Point_3> pts;
  for (const Vec3& p : mesh.vertices) pts.emplace_back(p.x(), p.y(), p.z());
  for (const Vec3& p : d.scaffold_points) pts.emplace_back(p.x(), p.y(), p.z());
  ASSERT_EQ(d.far_points.size(), 8u);
  for (const Vec3& p : d.far_points) pts.emplace_back(p.x(), p.y(), p.z());
  std::set<std::array<int, 3>> faces;
  std::map<std::array<int, 3>, int> face_uses;
  std::size_t not_empty = 0, flat = 0, negative = 0, scaffold_tets = 0;
  double volume = 0.0;
  const auto side = K().side_of_bounded_sphere_3_object();
  for (const auto& t : d.tetrahedra) {
    for (int v : t) ASSERT_TRUE(v >= 0 && v < static_cast<int>(pts.size()));
    const int n = static_cast<int>(mesh.vertices.size());
    scaffold_tets += t[0] >= n || t[1] >= n || t[2] >= n || t[3] >= n;
    const CGAL::Orientation o = CGAL::orientation(pts[t[0]], pts[t[1]], pts[t[2]], pts[t[3]]);
    flat += o == CGAL::COPLANAR;
    negative += o == CGAL::NEGATIVE;
    volume += CGAL::volume(pts[t[0]], pts[t[1]], pts[t[2]], pts[t[3]]);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (static_cast<int>(i) == t[0] || static_cast<int>(i) == t[1] || static_cast<int>(i) == t[2] ||
          static_cast<int>(i) == t[3])
        continue;
      if (side(pts[t[0]], pts[t[1]], pts[t[2]], pts[t[3]], pts[i]) == CGAL::ON_BOUNDED_SIDE) ++not_empty;
    }
    for (int k = 0; k < 4; ++k) {
      std::array<int, 3> f{t[(k + 1) % 4], t[(k + 2) % 4], t[(k + 3) % 4]};
      std::sort(f.begin(), f.end());
      faces.insert(f);
      ++face_uses[f];
    }
  }
  EXPECT_EQ(flat, 0u);
  EXPECT_EQ(negative, 0u);
  const double edge = (d.far_points[7] - d.far_points[0]).x();
  EXPECT_NEAR(volume, edge * edge * edge, 1e-9 * edge * edge * edge) << "the tetrahedra do not tile the cube";
  const int first_far = static_cast<int>(mesh.vertices.size() + d.scaffold_points.size());
  std::size_t open_faces = 0;
  for (const auto& [f, uses] : face_uses) {
    // A face of the cube itself: three corners with one coordinate in common.
    bool on_cube = f[0] >= first_far;
    if (on_cube) {
      const Vec3 &p0 = d.far_points[f[0] - first_far], &p1 = d.far_points[f[1] - first_far],
                 &p2 = d.far_points[f[2] - first_far];
      on_cube = false;
      for (int axis = 0; axis < 3; ++axis) on_cube |= p0[axis] == p1[axis] && p1[axis] == p2[axis];
    }
    open_faces += uses != (on_cube ? 1 : 2);
  }
  EXPECT_EQ(open_faces, 0u) << "faces not shared by two tetrahedra inside the cube";
  EXPECT_EQ(not_empty, 0u) << "tetrahedra whose circumsphere holds a sample or scaffold point";
  EXPECT_GT(scaffold_tets, 0u);
  std::size_t missing = 0;
  for (const Triangle& tri : mesh.triangles) {
    std::array<int, 3> f{tri[0], tri[1], tri[2]};
    std::sort(f.begin(), f.end());
    missing += !faces.count(f);
  }
  EXPECT_EQ(missing, 0u) << "mesh triangles that are not faces of the retained triangulation";
}

// =============================================================================================
// Parameter validation.

TEST(RubMesherBehaviour, ParameterValidation) {
  auto params = [](double eps, double gamma) {
    RubParameters p;
    p.epsilon = eps;
    p.gamma = gamma;
    return p;
  };
  const double nan = std::nan("");
  struct Bad {
    RubParameters p;
    const char* names;  // the parameter the message must name
  };
  const Bad bad[] = {
      {params(0.279, 0.15), "epsilon"},  {params(0.30, 0.15), "epsilon"},
      {params(0.0, 0.15), "epsilon"},    {params(-0.1, 0.05), "epsilon"},
      {params(nan, 0.15), "epsilon"},    {params(0.18, 0.18 / 1.18 + 1e-6), "gamma"},
      {params(0.18, 0.16), "gamma"},     {params(0.18, 0.0), "gamma"},
      {params(0.18, -0.15), "gamma"},    {params(0.18, nan), "gamma"},
  };
  Atoms atoms;
  atoms.add(Vec3(0, 0, 0), 1.5);
  const SkinModel skin(atoms.centers, atoms.radii, default_skin());
  const SkinTopology topo = compute_topology(skin);
  for (const Bad& b : bad) {
    SCOPED_TRACE("epsilon " + std::to_string(b.p.epsilon) + " gamma " + std::to_string(b.p.gamma));
    try {
      skinmesh::surface::validate(b.p);
      ADD_FAILURE() << "validate accepted bad parameters";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(b.names), std::string::npos) << "message: " << e.what();
    }
    EXPECT_THROW(rub_mesh(skin, topo, b.p), std::invalid_argument);
  }
  // The limits themselves are accepted.
  EXPECT_NO_THROW(skinmesh::surface::validate(params(0.278, 0.278 / 1.278)));
  EXPECT_NO_THROW(skinmesh::surface::validate(params(0.18, 0.18 / 1.18)));
  EXPECT_NO_THROW(skinmesh::surface::validate(RubParameters{}));
  // The other knobs: placement factor in (1, 3], scaffold clearance in [0.6, 10].
  for (const double f : {1.0, 0.5, 3.5, nan}) {
    RubParameters p;
    p.placement_factor = f;
    EXPECT_THROW(skinmesh::surface::validate(p), std::invalid_argument) << "placement factor " << f;
  }
  for (const double c : {0.59, 0.0, 10.5, nan}) {
    RubParameters p;
    p.scaffold_clearance = c;
    EXPECT_THROW(skinmesh::surface::validate(p), std::invalid_argument) << "scaffold clearance " << c;
  }
  RubParameters edge;
  edge.placement_factor = 3.0;
  edge.scaffold_clearance = 0.6;
  EXPECT_NO_THROW(skinmesh::surface::validate(edge));
}

// =============================================================================================
// Degenerate inputs: mesh correctly or throw with a message, never hang or crash.

TEST(RubMesherDegenerate, MeshCorrectlyOrThrowNeverHang) {
  struct Case {
    std::string name;
    Atoms atoms;
    double probe;
  };
  std::vector<Case> cases;
  {
    Atoms a;  // 3 x 3 grid in the plane z = 0: co-planar centres, one blob
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) a.add(Vec3(1.5 * i, 1.5 * j, 0.0), 1.5);
    cases.push_back({"co-planar 3x3 grid", a, kProbe});
  }
  {
    Atoms a;  // co-planar square, probe 0: a flat ring of four atoms (genus 1)
    for (int i = 0; i < 4; ++i) a.add(Vec3(i & 1 ? 2.6 : 0.0, i & 2 ? 2.6 : 0.0, 0.0), 1.0);
    cases.push_back({"co-planar square probe 0", a, 0.0});
  }
  for (double probe : {kProbe, 0.0}) {
    Atoms a;  // cube corners, equal radii: co-spherical (8 points on one sphere)
    const double side = probe > 0 ? 3.0 : 2.5;
    for (int i = 0; i < 8; ++i) a.add(Vec3(i & 1 ? side : 0, i & 2 ? side : 0, i & 4 ? side : 0), probe > 0 ? 1.5 : 1.0);
    cases.push_back({probe > 0 ? "cube corners" : "cube corners probe 0 (frame, genus 5)", a, probe});
  }
  {
    Atoms a;  // octahedral molecule (SF6-like): symmetric
    a.add(Vec3(0, 0, 0), 1.8);
    for (int i = 0; i < 6; ++i) {
      Vec3 p(0, 0, 0);
      p[i / 2] = i % 2 ? 1.6 : -1.6;
      a.add(p, 1.47);
    }
    cases.push_back({"octahedral symmetric", a, kProbe});
    cases.push_back({"octahedral symmetric probe 0", a, 0.0});
  }
  // Regular tetrahedra of equal atoms (edge 2 sqrt(2) h, skin ball radius 2.12): h = 1.1 fills
  // the whole alpha complex (a solid blob); h = 1.5 makes every pair of balls exactly tangent,
  // six pinch points (a singular skin).
  for (double h : {1.1, 1.5}) {
    Atoms a;
    a.add(Vec3(h, h, h), 1.5);
    a.add(Vec3(h, -h, -h), 1.5);
    a.add(Vec3(-h, h, -h), 1.5);
    a.add(Vec3(-h, -h, h), 1.5);
    cases.push_back({h < 1.5 ? "regular tetrahedron probe 0" : "regular tetrahedron, pairwise tangent balls, probe 0",
                     a, 0.0});
  }
  {
    Atoms a;  // a small atom buried inside a big one: its ball is hidden
    a.add(Vec3(0, 0, 0), 3.0);
    a.add(Vec3(0.5, 0.2, 0.0), 1.0);
    cases.push_back({"buried atom", a, kProbe});
  }
  {
    Atoms a;
    a.add(Vec3(0, 0, 0), 1.7);
    cases.push_back({"single atom", a, kProbe});
  }
  // Two equal atoms whose skin balls (radius R = sqrt(2) (r + probe)) are tangent, slightly
  // overlapping (a neck with a waist of about 0.06 A) and slightly apart.
  for (double factor : {1.0 - 1e-4, 1.0, 1.0 + 1e-4}) {
    Atoms a;
    const double big_r = std::sqrt(2.0) * (1.5 + kProbe);
    a.add(Vec3(0, 0, 0), 1.5);
    a.add(Vec3(2.0 * big_r * factor, 0, 0), 1.5);
    std::ostringstream name;
    name << "two atoms, distance " << factor << " x tangent";
    cases.push_back({name.str(), a, kProbe});
  }
  {
    Atoms a;  // collinear atoms: a rod
    for (int i = 0; i < 5; ++i) a.add(Vec3(1.5 * i, 0, 0), 1.5);
    cases.push_back({"collinear rod", a, kProbe});
    Atoms b;  // collinear beads with necks, probe 0
    for (int i = 0; i < 5; ++i) b.add(Vec3(2.5 * i, 0, 0), 1.0);
    cases.push_back({"collinear beads probe 0", b, 0.0});
  }

  RubParameters rp;
  rp.max_insertions = 2'000'000;  // a runaway front throws instead of eating the memory
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const SkinParameters sp{c.probe, kShrink};
    const Isolated iso = mesh_isolated(c.atoms, sp, rp, 120.0);
    switch (iso.outcome) {
      case Isolated::Outcome::timed_out:
        ADD_FAILURE() << c.name << ": mesher hung: " << iso.message;
        continue;
      case Isolated::Outcome::crashed:
        ADD_FAILURE() << c.name << ": mesher crashed: " << iso.message;
        continue;
      case Isolated::Outcome::threw:
        std::cout << "degenerate " << c.name << ": threw after " << iso.seconds << " s: " << iso.message << "\n";
        EXPECT_GT(iso.message.size(), 20u) << "exception without a clear message";
        continue;
      case Isolated::Outcome::meshed:
        break;
    }
    const SkinModel skin(c.atoms.centers, c.atoms.radii, sp);
    const SkinTopology topo = compute_topology(skin);
    SurfaceMesh mesh = iso.mesh;
    mesh.shells = topo.shells;
    const Summary s = check_mesh(skin, topo, mesh, rp, c.name, CheckOptions{true, false});
    if (!iso.warnings.empty()) std::cout << "degenerate " << c.name << ": mesher warnings:\n" << iso.warnings;
    std::cout << "degenerate " << c.name << ": betti " << topo.b0 << " " << topo.b1 << " " << topo.b2 << ", "
              << s.shells_with_triangles << " shells, chi " << s.analysis.euler() << ", " << mesh.vertices.size()
              << " vertices, " << mesh.triangles.size() << " triangles, min angle " << s.analysis.min_angle_deg
              << ", " << iso.seconds << " s\n";
  }
}

// The sample estimate that sizes the blocks and the memory guard: a fixed value per skin (it
// must not change with the thread count or the order spheres are tested in), near the samples
// the mesher places.
TEST(RubMesherEstimate, LysozymeEstimateIsFixedAndNearThePlacedSamples) {
  const Atoms atoms = load_molecule("2lzt.pqr");
  const SkinModel skin(atoms.centers, atoms.radii, SkinParameters{1.4, 0.5});
  const double estimate = estimate_samples(skin, 0.15);
  EXPECT_NEAR(estimate, 32986.7, 0.1);
  EXPECT_DOUBLE_EQ(estimate_samples(skin, 0.3), estimate / 4) << "area over gamma squared";
  RubParameters rp;
  rp.retain_triangulation = false;
  const auto placed = static_cast<double>(rub_mesh(skin, compute_topology(skin), rp).mesh.vertices.size());
  EXPECT_NEAR(estimate / placed, 1.0, 0.15) << placed << " samples placed";
}
