// The rub volume backend: our own Delaunay refinement seeded by the mesher's retained
// triangulation. The hand-off is checked as a Delaunay triangulation, and the meshes are held to
// the quality bounds themselves (every tet), to the kept surface, to the enclosed volumes and to
// determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "domain.hpp"
#include "rub_triangulation.hpp"
#include "skinmesh/io/read_molecule.hpp"
#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/topology.hpp"
#include "skinmesh/volume/volume.hpp"
#include "test_rub_results.hpp"

namespace sv = skinmesh::volume;
using skinmesh::surface::RubResult;
using skinmesh::surface::SurfaceMesh;
using skinmesh::surface::Vec3;

namespace {

using skinmesh::test::rub_of;

sv::VolumeParameters rub_params(sv::CavityMode cavities = sv::CavityMode::separate) {
  sv::VolumeParameters p;
  p.backend = sv::Backend::rub;
  p.cavities = cavities;
  return p;
}

// Volume the shells enclose: outer shells positive; cavity shells (oriented into the cavity)
// negative, so with_cavities gives the molecule with its cavities cut out.
double enclosed(const SurfaceMesh& s, bool outer_shells, bool cavity_shells) {
  double six = 0.0;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const bool cavity = s.shells[s.triangle_shell[t]].cavity;
    if (cavity ? !cavity_shells : !outer_shells) continue;
    const auto& tri = s.triangles[t];
    six += s.vertices[tri[0]].dot(s.vertices[tri[1]].cross(s.vertices[tri[2]]));
  }
  return six / 6.0;
}

TEST(RubHandoff, RetainedTriangulationWithOuterBoundaryIsDelaunayAndHoldsTheSurface) {
  const RubResult& rub = rub_of("gly.pqr", 1.4);
  const sv::VolumeParameters params = rub_params();
  const sv::detail::Domain domain = sv::detail::build_domain(rub.mesh, params);
  sv::detail::rub::Seeded seeded;
  sv::detail::rub::seed_from_retained(domain, rub, seeded);
  const auto& dt = seeded.dt;
  EXPECT_TRUE(dt.is_valid(false)) << "not a valid Delaunay triangulation";
  const std::size_t n_points = domain.points.size() + rub.delaunay.scaffold_points.size();
  EXPECT_EQ(dt.number_of_vertices(), n_points) << "far points must be gone, every domain and scaffold point in";
  // The hull is the outer boundary's: every infinite cell's finite vertices are outer points.
  std::size_t hull_facets = 0, foreign = 0;
  for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c) {
    if (!dt.is_infinite(c)) continue;
    ++hull_facets;
    for (int i = 0; i < 4; ++i) {
      if (dt.is_infinite(c->vertex(i))) continue;
      const int id = c->vertex(i)->info();
      foreign += id < static_cast<int>(domain.surface_points) || id >= static_cast<int>(domain.points.size());
    }
  }
  EXPECT_GT(hull_facets, 0u);
  EXPECT_EQ(foreign, 0u);
  // Every kept triangle is a facet with finite cells on both sides, and its protecting ball is
  // empty of every vertex.
  std::size_t missing = 0, ball_not_empty = 0;
  for (std::size_t t = 0; t < domain.outer_first; ++t) {
    const auto& tri = domain.triangles[t];
    sv::detail::rub::DT::Cell_handle c;
    int i = 0, j = 0, k = 0;
    if (!dt.is_facet(seeded.domain_vertex[tri[0]], seeded.domain_vertex[tri[1]], seeded.domain_vertex[tri[2]], c, i, j, k)) {
      ++missing;
    }
  }
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
    ball_not_empty += seeded.protecting.contains(sv::detail::rub::to_vec(v->point())) &&
                      v->info() >= static_cast<int>(domain.surface_points);
  }
  EXPECT_EQ(missing, 0u);
  EXPECT_EQ(seeded.protecting.size(), domain.outer_first);
  EXPECT_EQ(ball_not_empty, 0u) << "points other than surface vertices inside protecting balls";
}

TEST(RubHandoff, MissingOrForeignTriangulationIsAClearError) {
  RubResult rub = rub_of("gly.pqr", 1.4);
  RubResult without = rub;
  without.delaunay = {};
  try {
    sv::mesh_volume(without, rub_params());
    ADD_FAILURE() << "no error without the retained triangulation";
  } catch (const sv::VolumeError& e) {
    EXPECT_NE(std::string(e.what()).find("retained"), std::string::npos) << e.what();
  }
  // A surface triangle the triangulation does not have: two vertices of one triangle swapped
  // for far-apart ones.
  RubResult foreign = rub;
  foreign.mesh.triangles[0][1] = foreign.mesh.triangles[foreign.mesh.triangles.size() / 2][0];
  try {
    sv::mesh_volume(foreign, rub_params());
    ADD_FAILURE() << "no error for a triangle that is not in the triangulation";
  } catch (const sv::VolumeError& e) {
    EXPECT_FALSE(std::string(e.what()).empty());
  }
}

// Quality bounds on every tet, the surface kept exactly, volumes, orientation.
class RubQuality : public ::testing::TestWithParam<std::tuple<std::string, double, sv::CavityMode>> {};

TEST_P(RubQuality, EveryTetMeetsTheBoundsAndTheSurfaceIsKept) {
  const auto& [file, probe, cavities] = GetParam();
  const RubResult& rub = rub_of(file, probe);
  const sv::VolumeParameters p = rub_params(cavities);
  const sv::VolumeResult r = sv::mesh_volume(rub, p);
  const sv::VolumeMesh& m = r.mesh;
  ASSERT_GT(m.tets.size(), 0u);
  std::size_t below_18 = 0, above_150 = 0, radius_edge_above_2 = 0, nonpositive = 0;
  double smallest = 180.0, largest = 0.0;
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    smallest = std::min(smallest, r.tet_quality.min_dihedral[t]);
    largest = std::max(largest, r.tet_quality.max_dihedral[t]);
    below_18 += r.tet_quality.min_dihedral[t] < 18.0 - 1e-9;
    above_150 += r.tet_quality.max_dihedral[t] > 150.0 + 1e-9;
    radius_edge_above_2 += r.tet_quality.radius_edge[t] > 2.0 + 1e-9;
    const auto& v = m.tets[t];
    const double det = (m.points[v[1]] - m.points[v[0]]).dot((m.points[v[2]] - m.points[v[0]]).cross(m.points[v[3]] - m.points[v[0]]));
    nonpositive += !(det > 0.0);
  }
  std::cout << file << " probe " << probe << " " << sv::to_string(cavities) << ": " << m.tets.size() << " tets, dihedral "
            << smallest << " .. " << largest << "\n";
  EXPECT_EQ(below_18, 0u) << "smallest dihedral " << smallest;
  EXPECT_EQ(above_150, 0u) << "largest dihedral " << largest;
  EXPECT_EQ(radius_edge_above_2, 0u);
  EXPECT_EQ(nonpositive, 0u);
  EXPECT_TRUE(r.targets_met());

  EXPECT_TRUE(r.conformity.surface_exact);
  for (const auto& problem : r.conformity.problems) ADD_FAILURE() << problem;
  EXPECT_EQ(r.conformity.surface_steiner_points, 0u);
  EXPECT_EQ(r.conformity.surface_points_moved, 0u);
  for (std::size_t i = 0; i < m.surface_points; ++i) ASSERT_EQ(m.points[i], rub.mesh.vertices[m.surface_vertex[i]]);

  // Region volumes are the volumes the surface encloses.
  const double outer = enclosed(rub.mesh, true, false), cavity = -enclosed(rub.mesh, false, true);
  const auto& q = r.quality;
  const double tol = 1e-6 * r.domain.volume;
  switch (cavities) {
    case sv::CavityMode::separate:
      EXPECT_NEAR(q.region_volume[sv::kRegionMolecule], outer - cavity, tol);
      EXPECT_NEAR(q.region_volume[sv::kRegionCavity], cavity, tol);
      break;
    case sv::CavityMode::solvent:
      EXPECT_NEAR(q.region_volume[sv::kRegionMolecule], outer - cavity, tol);
      EXPECT_EQ(q.region_tets[sv::kRegionCavity], 0u);
      break;
    case sv::CavityMode::molecule:
      EXPECT_NEAR(q.region_volume[sv::kRegionMolecule], outer, tol);
      EXPECT_EQ(q.region_tets[sv::kRegionCavity], 0u);
      break;
  }
  EXPECT_NEAR(q.region_volume[1] + q.region_volume[2] + q.region_volume[3], r.domain.volume, tol);
}

INSTANTIATE_TEST_SUITE_P(
    Volume, RubQuality,
    ::testing::Values(std::make_tuple("born-ion.pqr", 0.0, sv::CavityMode::separate),
                      std::make_tuple("gly.pqr", 1.4, sv::CavityMode::separate),
                      std::make_tuple("pept.pdb", 1.4, sv::CavityMode::separate),
                      std::make_tuple("2lzt.pqr", 1.4, sv::CavityMode::separate),
                      std::make_tuple("2lzt.pqr", 0.0, sv::CavityMode::separate),
                      std::make_tuple("2lzt.pqr", 0.0, sv::CavityMode::solvent),
                      std::make_tuple("2lzt.pqr", 0.0, sv::CavityMode::molecule)),
    [](const auto& p) {
      std::string name = std::get<0>(p.param);
      name = name.substr(0, name.find('.'));
      std::replace(name.begin(), name.end(), '-', '_');
      return name + (std::get<1>(p.param) == 0.0 ? "_probe0_" : "_") + sv::to_string(std::get<2>(p.param));
    });

TEST(RubVolume, TwoLysozymeShellsAtProbeZero) {
  // The probe-0 surface of 2lzt has 64 shells, 63 of them cavities: each one a region boundary.
  const RubResult& rub = rub_of("2lzt.pqr", 0.0);
  std::size_t cavities = 0;
  for (const auto& s : rub.mesh.shells) cavities += s.cavity;
  EXPECT_EQ(rub.mesh.shells.size(), 64u);
  EXPECT_EQ(cavities, 63u);
}

TEST(RubVolume, MaxVolumeHoldsForEveryTet) {
  // The size rule alone would leave tets of up to about twice the volume of the regular tet of
  // the capped edge; the volume bound is refined and improved for on its own.
  const RubResult& rub = rub_of("born-ion.pqr", 0.0);
  sv::VolumeParameters p = rub_params();
  p.max_volume = 20.0;
  const sv::VolumeResult r = sv::mesh_volume(rub, p);
  EXPECT_TRUE(r.conformity.surface_exact);
  EXPECT_LE(r.quality.volume.max, 20.0 * (1 + 1e-9));
  for (const sv::TargetCheck& t : r.targets) EXPECT_TRUE(t.met) << t.name << ": " << t.achieved;
  EXPECT_GE(r.quality.min_dihedral.min, 18.0);
  EXPECT_LE(r.quality.max_dihedral.max, 150.0);
}

TEST(RubVolume, SmallMarginsMeshWithTheScaffoldInsideTheOuterBoundary) {
  // The solvent lattice of the scaffold reaches past an outer sphere this close; its points
  // outside must go, or tets would lie outside the domain.
  const RubResult& rub = rub_of("gly.pqr", 1.4);
  for (double margin : {0.01, 2.0}) {
    sv::VolumeParameters p = rub_params();
    p.margin = margin;
    const sv::VolumeResult r = sv::mesh_volume(rub, p);
    EXPECT_TRUE(r.conformity.surface_exact) << "margin " << margin;
    for (const auto& problem : r.conformity.problems) ADD_FAILURE() << "margin " << margin << ": " << problem;
    const auto& q = r.quality;
    EXPECT_NEAR(q.region_volume[1] + q.region_volume[2] + q.region_volume[3], r.domain.volume, 1e-6 * r.domain.volume);
    EXPECT_NEAR(q.region_volume[sv::kRegionMolecule], enclosed(rub.mesh, true, false), 1e-6 * r.domain.volume);
  }
}

TEST(RubVolume, OuterBoxOnTheSurfaceIsAnErrorThatNamesTheMargin) {
  // Box points 0.01 A from the surface fall inside surface triangles' empty spheres, which the
  // retained triangulation cannot keep: the error says what to change.
  const RubResult& rub = rub_of("gly.pqr", 1.4);
  sv::VolumeParameters p = rub_params();
  p.outer_shape = sv::OuterShape::box;
  p.margin = 0.01;
  try {
    sv::mesh_volume(rub, p);
    ADD_FAILURE() << "no error for an outer box 0.01 A from the surface";
  } catch (const sv::VolumeError& e) {
    EXPECT_NE(std::string(e.what()).find("--margin"), std::string::npos) << e.what();
  }
  p.margin = 1.0;
  EXPECT_TRUE(sv::mesh_volume(rub, p).conformity.surface_exact);
}

TEST(RubVolume, Deterministic) {
  const RubResult& rub = rub_of("gly.pqr", 1.4);
  const sv::VolumeResult a = sv::mesh_volume(rub, rub_params());
  const sv::VolumeResult b = sv::mesh_volume(rub, rub_params());
  EXPECT_TRUE(a.mesh.points == b.mesh.points);
  EXPECT_TRUE(a.mesh.tets == b.mesh.tets);
  EXPECT_TRUE(a.mesh.tet_region == b.mesh.tet_region);
}

}  // namespace
