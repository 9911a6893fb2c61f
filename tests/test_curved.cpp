// Tests of second-order (curved) volume meshes: the Bezier Jacobian coefficients against the
// determinant evaluated directly from the ten-node map, then meshes curved by mesh_volume checked
// with figures computed here: every tet's control values from the written node positions, the
// surface edges' nodes against the skin model (and for the Born ion's sphere against the exact
// radius), the outer-sphere nodes against the sphere, and the writers read back with VTK's XML
// reader and gmsh's own reader. Per-molecule figures are printed ("[curved] ...") for reports.
#include <gtest/gtest.h>

#include <gmsh.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "skinmesh/io/read_molecule.hpp"
#include "skinmesh/io/volume_mesh_io.hpp"
#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/topology.hpp"
#include "skinmesh/volume/tet_mesh_data.hpp"
#include "skinmesh/volume/volume.hpp"
#include "test_scratch.hpp"

namespace sv = skinmesh::volume;
namespace fs = std::filesystem;
using skinmesh::surface::SkinModel;
using skinmesh::surface::Vec3;

namespace {

const std::string kMoleculeDir = std::string(SKINMESH_SHARED_DIR) + "/data/molecules/";

// VTK's edge order of a ten-node tet (node 4 + k on edge kEdges[k]).
constexpr int kEdges[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};

// ---- an independent evaluation of the ten-node map's Jacobian determinant ----

// The gradient of the quadratic Lagrange basis function of node n with respect to the reference
// coordinates (xi1, xi2, xi3), at barycentric coordinates l (l[0] = 1 - xi1 - xi2 - xi3).
Vec3 basis_gradient(int n, const std::array<double, 4>& l) {
  // d lambda_i / d xi_k: lambda_0 = 1 - sum, lambda_k = xi_k.
  auto dl = [](int i) { return i == 0 ? Vec3(-1, -1, -1) : Vec3::Unit(i - 1); };
  if (n < 4) return (4.0 * l[n] - 1.0) * dl(n);
  const int i = kEdges[n - 4][0], j = kEdges[n - 4][1];
  return 4.0 * (l[i] * dl(j) + l[j] * dl(i));
}

double direct_jacobian(const std::array<Vec3, 10>& x, const std::array<double, 4>& l) {
  Eigen::Matrix3d jac = Eigen::Matrix3d::Zero();
  for (int n = 0; n < 10; ++n) jac += x[n] * basis_gradient(n, l).transpose();
  return jac.determinant();
}

// sum over |g| = 3 of 3!/g! l^g b_g, the coefficients in the order jacobian_bezier_coefficients
// documents implicitly: g0 from 3 down, then g1, then g2.
double bernstein_sum(const std::array<double, 20>& b, const std::array<double, 4>& l) {
  double sum = 0.0;
  int n = 0;
  const int fact[4] = {1, 1, 2, 6};
  for (int a = 3; a >= 0; --a)
    for (int c1 = 3 - a; c1 >= 0; --c1)
      for (int c2 = 3 - a - c1; c2 >= 0; --c2) {
        const int c3 = 3 - a - c1 - c2;
        const double multinomial = 6.0 / (fact[a] * fact[c1] * fact[c2] * fact[c3]);
        sum += b[n++] * multinomial * std::pow(l[0], a) * std::pow(l[1], c1) * std::pow(l[2], c2) *
               std::pow(l[3], c3);
      }
  return sum;
}

std::array<Vec3, 10> straight_tet(const std::array<Vec3, 4>& v) {
  std::array<Vec3, 10> x;
  for (int k = 0; k < 4; ++k) x[k] = v[k];
  for (int k = 0; k < 6; ++k) x[4 + k] = 0.5 * (v[kEdges[k][0]] + v[kEdges[k][1]]);
  return x;
}

std::array<double, 4> random_barycentric(std::mt19937& rng) {
  std::exponential_distribution<double> e(1.0);
  std::array<double, 4> l{e(rng), e(rng), e(rng), e(rng)};
  const double s = l[0] + l[1] + l[2] + l[3];
  for (double& v : l) v /= s;
  return l;
}

TEST(BezierJacobian, StraightTetGivesItsDeterminantEverywhere) {
  const std::array<Vec3, 4> v = {Vec3(0.1, -0.2, 0.3), Vec3(1.7, 0.1, -0.2), Vec3(0.4, 1.3, 0.2),
                                 Vec3(0.2, 0.3, 1.1)};
  const double det = (v[1] - v[0]).dot((v[2] - v[0]).cross(v[3] - v[0]));
  ASSERT_GT(det, 0.0);
  for (double b : sv::jacobian_bezier_coefficients(straight_tet(v))) EXPECT_NEAR(b, det, 1e-12 * det);
}

TEST(BezierJacobian, IsTheDeterminantOfTheTenNodeMap) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> shift(-0.15, 0.15);
  for (int trial = 0; trial < 50; ++trial) {
    std::array<Vec3, 10> x = straight_tet({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)});
    for (int k = 4; k < 10; ++k) x[k] += Vec3(shift(rng), shift(rng), shift(rng));
    const auto b = sv::jacobian_bezier_coefficients(x);
    for (int p = 0; p < 20; ++p) {
      const auto l = random_barycentric(rng);
      EXPECT_NEAR(bernstein_sum(b, l), direct_jacobian(x, l), 1e-12);
    }
    // At a vertex the cubic equals its corner control value.
    EXPECT_NEAR(b[0], direct_jacobian(x, {1, 0, 0, 0}), 1e-12);
  }
}

TEST(BezierJacobian, FoldedTetHasANegativeControlValue) {
  // The node of edge 01 pulled past the opposite face: the map folds, and det J < 0 near it.
  std::array<Vec3, 10> x = straight_tet({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)});
  x[4] = Vec3(0.5, 0.9, 0.9);
  const auto b = sv::jacobian_bezier_coefficients(x);
  EXPECT_LT(direct_jacobian(x, {0.5, 0.5, 0, 0}), 0.0);
  EXPECT_LT(*std::min_element(b.begin(), b.end()), 0.0);
}

// ---- curved meshes of molecules ----

struct Curved {
  std::unique_ptr<SkinModel> skin;
  skinmesh::surface::RubResult rub;
  sv::VolumeResult result;
  skinmesh::io::TetMeshData data;
  double seconds = 0.0;
};

// Atoms meshed and curved once per program, name (a file, or a made-up molecule) and parameters.
const Curved& curved_atoms(const std::string& name, const std::vector<Vec3>& centres,
                           const std::vector<double>& radii, double probe, sv::Backend backend) {
  static std::map<std::tuple<std::string, double, int>, std::unique_ptr<Curved>> cache;
  auto& slot = cache[{name, probe, static_cast<int>(backend)}];
  if (!slot) {
    const std::string& file = name;
    auto fresh = std::make_unique<Curved>();
    Curved* c = fresh.get();
    skinmesh::surface::SkinParameters skin_params;
    skin_params.probe = probe;
    c->skin = std::make_unique<SkinModel>(centres, radii, skin_params);
    c->rub = skinmesh::surface::rub_mesh(*c->skin, skinmesh::surface::compute_topology(*c->skin));
    sv::VolumeParameters params;
    params.backend = backend;
    params.order = 2;
    const auto start = std::chrono::steady_clock::now();
    c->result = sv::mesh_volume(c->rub, params, c->skin.get());
    c->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    c->data = sv::to_tet_mesh_data(c->result);
    const auto& k = c->result.curving;
    std::cout << "[curved] " << file << " probe " << probe << " " << sv::to_string(backend) << ": "
              << c->result.mesh.tets.size() << " tets, " << k.edge_nodes << " edge nodes, " << k.skin_edges
              << " skin edges (max distance " << k.max_skin_distance << " A), " << k.sphere_edges
              << " sphere edges, " << k.curved_tets << " curved tets, " << k.straightened_tets
              << " straightened (" << k.straightened_edges << " edges), " << k.unprojected_edges
              << " unprojected, min scaled Jacobian " << k.min_scaled_jacobian << ", curving " << k.seconds
              << " s of " << c->seconds << " s\n";
    slot = std::move(fresh);  // only once complete: a failed run is not cached half-made
  }
  return *slot;
}

// A molecule of the shared data folder.
const Curved& curved_of(const std::string& file, double probe, sv::Backend backend = sv::Backend::tetgen) {
  const auto molecule = skinmesh::io::read_molecule(kMoleculeDir + file);
  std::vector<Vec3> centres;
  for (const auto& p : molecule.positions) centres.emplace_back(p[0], p[1], p[2]);
  return curved_atoms(file, centres, molecule.radii, probe, backend);
}

// A hollow ball of 40 atoms at probe 0: an outer shell and one cavity shell (boundary 3).
const Curved& curved_hollow_ball() {
  std::vector<Vec3> centres;
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  const int n = 40;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(1.0 - z * z);
    centres.emplace_back(4.5 * r * std::cos(golden * i), 4.5 * r * std::sin(golden * i), 4.5 * z);
  }
  return curved_atoms("hollow ball", centres, std::vector<double>(n, 1.8), 0.0, sv::Backend::tetgen);
}

Vec3 point(const skinmesh::io::TetMeshData& d, int i) { return Vec3(d.points[i][0], d.points[i][1], d.points[i][2]); }

std::array<Vec3, 10> nodes_of(const skinmesh::io::TetMeshData& d, std::size_t t) {
  std::array<Vec3, 10> x;
  for (int k = 0; k < 10; ++k) x[k] = point(d, d.tets10[t][k]);
  return x;
}

// Every tet's 20 control values from the node positions as written: all positive.
void expect_all_valid(const Curved& c) {
  const auto& d = c.data;
  ASSERT_EQ(d.order, 2);
  ASSERT_EQ(d.tets10.size(), d.tets.size());
  std::size_t invalid = 0;
  double worst = 1.0;
  for (std::size_t t = 0; t < d.tets10.size(); ++t) {
    const auto x = nodes_of(d, t);
    const auto b = sv::jacobian_bezier_coefficients(x);
    const double low = *std::min_element(b.begin(), b.end());
    const double straight = (x[1] - x[0]).dot((x[2] - x[0]).cross(x[3] - x[0]));
    invalid += low <= 0.0;
    worst = std::min(worst, low / straight);
  }
  EXPECT_EQ(invalid, 0u);
  EXPECT_EQ(c.result.curving.invalid_tets, 0u);
  EXPECT_NEAR(worst, c.result.curving.min_scaled_jacobian, 1e-12);
  EXPECT_GT(worst, 0.0);
}

// The node of each edge of the boundary triangles with the given markers, once per edge.
std::map<std::pair<int, int>, int> boundary_edge_nodes(const skinmesh::io::TetMeshData& d, std::set<int> markers) {
  std::map<std::pair<int, int>, int> nodes;
  const int edges[3][2] = {{0, 1}, {1, 2}, {2, 0}};
  for (std::size_t t = 0; t < d.triangles6.size(); ++t) {
    if (markers.count(d.triangle_boundary[t]) == 0) continue;
    for (int k = 0; k < 3; ++k) {
      int a = d.triangles6[t][edges[k][0]], b = d.triangles6[t][edges[k][1]];
      nodes[{std::min(a, b), std::max(a, b)}] = d.triangles6[t][3 + k];
    }
  }
  return nodes;
}

// Skin-edge nodes on the skin (|f| / |grad f| <= 1e-9 A) except the straightened ones, which
// must be exactly as many as the report says; and the nodes are the ones the tets use.
void expect_surface_nodes_on_skin(const Curved& c) {
  const auto& d = c.data;
  const auto nodes = boundary_edge_nodes(d, {sv::kBoundaryMolecularSurface, sv::kBoundaryCavitySurface});
  ASSERT_EQ(nodes.size(), c.result.curving.skin_edges);
  std::size_t off = 0, moved = 0;
  double worst = 0.0;
  for (const auto& [edge, n] : nodes) {
    const Vec3 x = point(d, n);
    const double distance = std::abs(c.skin->value(x)) / c.skin->gradient(x).norm();
    if (distance > 1e-9) {
      ++off;
      continue;
    }
    worst = std::max(worst, distance);
    const Vec3 mid = 0.5 * (point(d, edge.first) + point(d, edge.second));
    moved += (x - mid).norm() > 1e-6 * (point(d, edge.first) - point(d, edge.second)).norm();
  }
  EXPECT_EQ(off, c.result.curving.straightened_edges + c.result.curving.unprojected_edges);
  EXPECT_LE(worst, 1e-9);
  // On the skin and, nearly always, away from the midpoint: the nodes really moved. (A chord can
  // lie on the skin: the necks are hyperboloids of one sheet, which hold straight lines.)
  EXPECT_GE(moved, nodes.size() * 9 / 10);
  // Straightening is the exception: at most 1 % of the skin edges.
  EXPECT_LE(off, nodes.size() / 100);
}

void expect_outer_nodes_on_sphere(const Curved& c) {
  const auto& d = c.data;
  const auto& dom = c.result.domain;
  ASSERT_EQ(dom.shape, sv::OuterShape::sphere);
  const auto nodes = boundary_edge_nodes(d, {sv::kBoundaryOuter});
  ASSERT_EQ(nodes.size(), c.result.curving.sphere_edges);
  ASSERT_GT(nodes.size(), 0u);
  for (const auto& [edge, n] : nodes) {
    EXPECT_NEAR((point(d, n) - dom.centre).norm(), dom.radius, 1e-9 * dom.radius);
  }
}

// Edges of no boundary triangle keep their midpoint.
void expect_interior_nodes_straight(const Curved& c) {
  const auto& d = c.data;
  const auto boundary = boundary_edge_nodes(d, {1, 2, 3});
  std::size_t checked = 0;
  for (std::size_t t = 0; t < d.tets10.size(); ++t) {
    for (int k = 0; k < 6; ++k) {
      const int a = d.tets10[t][kEdges[k][0]], b = d.tets10[t][kEdges[k][1]];
      if (boundary.count({std::min(a, b), std::max(a, b)})) continue;
      const Vec3 mid = 0.5 * (point(d, a) + point(d, b));
      ASSERT_LE((point(d, d.tets10[t][4 + k]) - mid).norm(), 1e-12 * (1.0 + mid.norm()));
      ++checked;
    }
  }
  EXPECT_GT(checked, 0u);
}

TEST(CurvedMesh, BornIonSphereIsValidAndOnTheSkin) {
  const Curved& c = curved_of("born-ion.pqr", 0.0);
  expect_all_valid(c);
  expect_surface_nodes_on_skin(c);
  expect_outer_nodes_on_sphere(c);
  expect_interior_nodes_straight(c);
  // Probe 0, one atom of radius 3: the skin is the 3 A sphere about the origin, exactly.
  for (const auto& [edge, n] : boundary_edge_nodes(c.data, {1})) {
    EXPECT_NEAR(point(c.data, n).norm(), 3.0, 1e-9);
  }
  // The straight mesh's checks are unchanged by curving.
  EXPECT_TRUE(c.result.conformity.surface_exact);
  EXPECT_EQ(c.result.quality.nonpositive_volumes, 0u);
}

TEST(CurvedMesh, GlycineWithProbeIsValidAndOnTheSkin) {
  // Every patch kind: spheres, hyperboloid necks and triangles, concave spheres.
  const Curved& c = curved_of("gly.pqr", 1.4);
  expect_all_valid(c);
  expect_surface_nodes_on_skin(c);
  expect_outer_nodes_on_sphere(c);
  expect_interior_nodes_straight(c);
}

TEST(CurvedMesh, CavitySurfaceNodesAreOnTheSkin) {
  // Probe 0 makes deep crevices between the atoms; tets straightened there leave their nodes off
  // the skin, counted.
  const Curved& c = curved_hollow_ball();
  const auto cavity = boundary_edge_nodes(c.data, {sv::kBoundaryCavitySurface});
  ASSERT_GT(cavity.size(), 0u);
  std::size_t on_skin = 0;
  for (const auto& [edge, n] : cavity) {
    const Vec3 x = point(c.data, n);
    on_skin += std::abs(c.skin->value(x)) / c.skin->gradient(x).norm() <= 1e-9;
  }
  EXPECT_GE(on_skin + c.result.curving.straightened_edges, cavity.size());
  expect_all_valid(c);
  expect_surface_nodes_on_skin(c);
  expect_outer_nodes_on_sphere(c);
  expect_interior_nodes_straight(c);
}

TEST(CurvedMesh, EveryBackendGivesAValidCurvedMesh) {
  for (const sv::Backend backend : {sv::Backend::cgal, sv::Backend::gmsh, sv::Backend::rub}) {
    SCOPED_TRACE(sv::to_string(backend));
    const Curved& c = curved_of("born-ion.pqr", 0.0, backend);
    expect_all_valid(c);
    expect_surface_nodes_on_skin(c);
    expect_outer_nodes_on_sphere(c);
  }
}

TEST(CurvedMesh, StraighteningMakesAFoldedTetValid) {
  // A flat solvent tet on the 3 A sphere: a surface triangle of edges about 1 A near the north
  // pole and an apex 0.016 A above its plane, below the 0.04 A the skin bulges over the edges.
  // With its nodes on the skin the curved face passes beyond the apex and the map folds (checked
  // below), so curve_mesh must straighten the tet and count it.
  const double s = 1.0 / (3.0 * std::sqrt(3.0)), z = 3.0 * std::sqrt(1.0 - s * s);
  sv::VolumeMesh mesh;
  for (int k = 0; k < 3; ++k) {
    const double phi = 2.0 * 3.14159265358979323846 * k / 3.0;
    mesh.points.push_back(Vec3(3.0 * s * std::cos(phi), 3.0 * s * std::sin(phi), z));
  }
  mesh.points.push_back(Vec3(0, 0, z + 0.016));
  mesh.surface_points = 3;
  mesh.tets = {{0, 1, 2, 3}};
  const auto& p = mesh.points;
  if ((p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0])) < 0) std::swap(mesh.tets[0][1], mesh.tets[0][2]);
  mesh.tet_region = {sv::kRegionSolvent};
  mesh.boundary_triangles = {{0, 1, 2}};
  mesh.boundary_marker = {sv::kBoundaryMolecularSurface};
  const SkinModel skin({Vec3::Zero()}, {3.0}, {0.0, 0.5});

  // The tet with its three surface edges' nodes radially on the sphere: folded.
  std::array<Vec3, 10> on_skin;
  for (int k = 0; k < 4; ++k) on_skin[k] = p[mesh.tets[0][k]];
  for (int k = 0; k < 6; ++k) {
    const int a = mesh.tets[0][kEdges[k][0]], b = mesh.tets[0][kEdges[k][1]];
    const Vec3 mid = 0.5 * (p[a] + p[b]);
    on_skin[4 + k] = (a < 3 && b < 3) ? Vec3(3.0 * mid.normalized()) : mid;
  }
  const auto folded = sv::jacobian_bezier_coefficients(on_skin);
  ASSERT_LE(*std::min_element(folded.begin(), folded.end()), 0.0);

  sv::DomainInfo domain;
  sv::CurvingReport report;
  const sv::CurvedMesh curved = sv::curve_mesh(mesh, domain, skin, report);
  std::array<Vec3, 10> x;
  for (int k = 0; k < 4; ++k) x[k] = p[curved.tets[0][k]];
  for (int k = 0; k < 6; ++k) x[4 + k] = curved.edge_nodes[curved.tets[0][4 + k] - 4];
  const auto b = sv::jacobian_bezier_coefficients(x);
  EXPECT_GT(*std::min_element(b.begin(), b.end()), 0.0);
  EXPECT_EQ(report.skin_edges, 3u);
  EXPECT_EQ(report.curved_tets, 1u);
  EXPECT_EQ(report.straightened_tets, 1u);
  EXPECT_EQ(report.straightened_edges, 3u);
  EXPECT_EQ(report.invalid_tets, 0u);
  EXPECT_GT(report.min_scaled_jacobian, 0.0);
}

// ---- writers, read back ----

std::string scratch(const std::string& name) { return (skinmesh_test::scratch_dir() / name).string(); }

TEST(CurvedWriters, VtuRoundTripThroughVtk) {
  const Curved& c = curved_of("born-ion.pqr", 0.0);
  const auto& d = c.data;
  const std::string path = scratch("born2.vtu");
  const auto written = skinmesh::io::write_volume_mesh(path, d);
  ASSERT_EQ(written.size(), 2u);
  EXPECT_EQ(written[1], scratch("born2.boundary.vtu"));

  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  ASSERT_EQ(grid->GetNumberOfPoints(), static_cast<vtkIdType>(d.points.size()));
  ASSERT_EQ(grid->GetNumberOfCells(), static_cast<vtkIdType>(d.tets10.size()));
  for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i) {
    double p[3];
    grid->GetPoint(i, p);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(p[k], d.points[i][k]);
  }
  for (vtkIdType t = 0; t < grid->GetNumberOfCells(); ++t) {
    ASSERT_EQ(grid->GetCellType(t), VTK_QUADRATIC_TETRA);
    vtkIdType n = 0;
    const vtkIdType* ids = nullptr;
    grid->GetCellPoints(t, n, ids);
    ASSERT_EQ(n, 10);
    for (int k = 0; k < 10; ++k) ASSERT_EQ(ids[k], d.tets10[t][k]);
  }
  vtkDataArray* region = grid->GetCellData()->GetArray("region");
  ASSERT_NE(region, nullptr);
  for (vtkIdType t = 0; t < grid->GetNumberOfCells(); ++t) ASSERT_EQ(region->GetTuple1(t), d.tet_region[t]);

  vtkNew<vtkXMLUnstructuredGridReader> breader;
  breader->SetFileName(written[1].c_str());
  breader->Update();
  vtkUnstructuredGrid* boundary = breader->GetOutput();
  ASSERT_EQ(boundary->GetNumberOfPoints(), static_cast<vtkIdType>(d.points.size()));
  ASSERT_EQ(boundary->GetNumberOfCells(), static_cast<vtkIdType>(d.triangles6.size()));
  vtkDataArray* marker = boundary->GetCellData()->GetArray("boundary");
  ASSERT_NE(marker, nullptr);
  for (vtkIdType t = 0; t < boundary->GetNumberOfCells(); ++t) {
    ASSERT_EQ(boundary->GetCellType(t), VTK_QUADRATIC_TRIANGLE);
    vtkIdType n = 0;
    const vtkIdType* ids = nullptr;
    boundary->GetCellPoints(t, n, ids);
    ASSERT_EQ(n, 6);
    for (int k = 0; k < 6; ++k) ASSERT_EQ(ids[k], d.triangles6[t][k]);
    ASSERT_EQ(marker->GetTuple1(t), d.triangle_boundary[t]);
  }
  // PolyData holds linear cells only: the .vtp writer refuses a second-order mesh.
  EXPECT_THROW(skinmesh::io::write_boundary_vtp(scratch("no.vtp"), d), std::invalid_argument);
  EXPECT_FALSE(fs::exists(scratch("no.vtp")));
}

// gmsh's tet10 node k is VTK's node kVtkOfGmsh[k] (gmsh's node-ordering chart).
constexpr int kVtkOfGmsh[10] = {0, 1, 2, 3, 4, 5, 6, 7, 9, 8};

TEST(CurvedWriters, GmshRoundTripThroughGmsh) {
  const Curved& c = curved_of("born-ion.pqr", 0.0);
  const auto& d = c.data;
  const std::string path = scratch("born2.msh");
  skinmesh::io::write_volume_mesh(path, d);

  gmsh::initialize();
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::open(path);
  // Nodes: tags i + 1 at the points.
  std::vector<std::size_t> tags;
  std::vector<double> coords, parametric;
  gmsh::model::mesh::getNodes(tags, coords, parametric);
  ASSERT_EQ(tags.size(), d.points.size());
  for (std::size_t i = 0; i < tags.size(); ++i)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(coords[3 * i + k], d.points[tags[i] - 1][k]);

  // Tets of each region, as gmsh reads them back, against ours in gmsh's order.
  std::map<int, std::vector<std::array<int, 10>>> ours;
  for (std::size_t t = 0; t < d.tets10.size(); ++t) ours[d.tet_region[t]].push_back(d.tets10[t]);
  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups, 3);
  ASSERT_EQ(groups.size(), ours.size());
  for (const auto& [dim, id] : groups) {
    std::string name;
    gmsh::model::getPhysicalName(dim, id, name);
    EXPECT_EQ(name, id == 1 ? "molecule" : id == 2 ? "solvent" : "cavity");
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(dim, id, entities);
    ASSERT_EQ(entities.size(), 1u);
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> element_tags, node_tags;
    gmsh::model::mesh::getElements(types, element_tags, node_tags, 3, entities[0]);
    ASSERT_EQ(types, std::vector<int>{11});
    const auto& mine = ours.at(id);
    ASSERT_EQ(node_tags[0].size(), 10 * mine.size());
    for (std::size_t t = 0; t < mine.size(); ++t)
      for (int k = 0; k < 10; ++k) ASSERT_EQ(node_tags[0][10 * t + k], mine[t][kVtkOfGmsh[k]] + 1u);
  }
  // Boundary triangles: triangle6, in the groups of their ids, named.
  gmsh::model::getPhysicalGroups(groups, 2);
  std::map<int, std::size_t> count;
  for (int b : d.triangle_boundary) ++count[b];
  ASSERT_EQ(groups.size(), count.size());
  for (const auto& [dim, id] : groups) {
    std::string name;
    gmsh::model::getPhysicalName(dim, id, name);
    EXPECT_EQ(name, id == 1 ? "molecular_surface" : id == 2 ? "outer_boundary" : "cavity_surface");
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(dim, id, entities);
    ASSERT_EQ(entities.size(), 1u);
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> element_tags, node_tags;
    gmsh::model::mesh::getElements(types, element_tags, node_tags, 2, entities[0]);
    ASSERT_EQ(types, std::vector<int>{9});
    EXPECT_EQ(element_tags[0].size(), count[id]);
  }
  // gmsh's own view of the elements: its Jacobians at the tets' integration points are positive.
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> element_tags, node_tags;
  gmsh::model::mesh::getElements(types, element_tags, node_tags, 3);
  std::vector<double> local, weights;
  gmsh::model::mesh::getIntegrationPoints(11, "Gauss4", local, weights);
  std::vector<double> jacobians, determinants, points;
  gmsh::model::mesh::getJacobians(11, local, jacobians, determinants, points);
  ASSERT_FALSE(determinants.empty());
  EXPECT_GT(*std::min_element(determinants.begin(), determinants.end()), 0.0);
  gmsh::finalize();
}

TEST(CurvedWriters, MeditUsesP2Keywords) {
  const Curved& c = curved_of("born-ion.pqr", 0.0);
  const auto& d = c.data;
  const std::string path = scratch("born2.mesh");
  skinmesh::io::write_volume_mesh(path, d);
  std::ifstream in(path);
  std::string word;
  std::map<std::string, std::size_t> counts;
  std::vector<std::array<int, 10>> tets;
  while (in >> word) {
    if (word == "Vertices" || word == "TrianglesP2" || word == "TetrahedraP2" || word == "Triangles" ||
        word == "Tetrahedra") {
      in >> counts[word];
      if (word == "TetrahedraP2") {
        for (std::size_t t = 0; t < counts[word]; ++t) {
          std::array<int, 10> v;
          int ref = 0;
          for (int& x : v) in >> x;
          in >> ref;
          for (int& x : v) --x;
          ASSERT_EQ(ref, d.tet_region[t]);
          tets.push_back(v);
        }
      }
    }
  }
  EXPECT_EQ(counts["Vertices"], d.points.size());
  EXPECT_EQ(counts["TrianglesP2"], d.triangles6.size());
  EXPECT_EQ(counts["TetrahedraP2"], d.tets10.size());
  EXPECT_EQ(counts.count("Tetrahedra"), 0u);
  EXPECT_EQ(counts.count("Triangles"), 0u);
  EXPECT_EQ(tets, d.tets10);
}

TEST(CurvedWriters, MalformedSecondOrderMeshIsRefused) {
  skinmesh::io::TetMeshData d = curved_of("born-ion.pqr", 0.0).data;
  d.tets10[5][2] = d.tets10[5][3];  // no longer the tet's own vertices
  EXPECT_THROW(skinmesh::io::check_tet_mesh(d), std::invalid_argument);
  d = curved_of("born-ion.pqr", 0.0).data;
  d.order = 3;
  EXPECT_THROW(skinmesh::io::write_volume_mesh(scratch("bad.msh"), d), std::invalid_argument);
  EXPECT_FALSE(fs::exists(scratch("bad.msh")));
}

// ---- the command line ----

int run(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(CurvedCommandLine, OrderTwoWritesQuadraticFilesAndBadOrdersAreRefused) {
  const std::string cli = SKINMESH_CLI;
  const std::string pqr = kMoleculeDir + "born-ion.pqr";
  const std::string vtu = scratch("cli2.vtu"), report = scratch("cli2.json");
  ASSERT_EQ(run(cli + " volume " + pqr + " --probe 0 --order 2 -q -o " + vtu + " --report " + report), 0);
  EXPECT_TRUE(fs::exists(scratch("cli2.boundary.vtu")));
  EXPECT_FALSE(fs::exists(scratch("cli2.boundary.vtp")));
  std::ifstream in(report);
  const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"straightened_tets\""), std::string::npos);
  EXPECT_NE(json.find("\"order\": 2"), std::string::npos);
  const std::string bad = scratch("cli3.vtu");
  EXPECT_EQ(run(cli + " volume " + pqr + " --probe 0 --order 3 -q -o " + bad), 105);
  EXPECT_EQ(run(cli + " volume " + pqr + " --probe 0 --order 0 -q -o " + bad), 105);
  EXPECT_FALSE(fs::exists(bad));
}

}  // namespace
