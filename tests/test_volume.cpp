// Tests of the volume stage (volume/volume.hpp) with checks independent of the stage's own
// report: tet volumes from determinants, the molecular surface looked up face by face with the
// side of each tet taken from the geometry, region volumes against the domain, and the quality
// targets recomputed and compared with what the report claims (a backend may miss a target,
// but never silently). Writers are checked by reading the files back (VTK's readers for
// .vtu/.vtp, a small reader here for Gmsh 4.1 and MEDIT).
// Per-molecule figures are printed on stdout ("[volume] ...") for the reports.
#include <gtest/gtest.h>

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "skinmesh/io/histogram_svg.hpp"
#include "skinmesh/io/read_molecule.hpp"
#include "skinmesh/io/volume_mesh_io.hpp"
#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/topology.hpp"
#include "skinmesh/volume/tet_mesh_data.hpp"
#include "skinmesh/volume/volume.hpp"
#include "test_rub_results.hpp"

namespace sv = skinmesh::volume;
namespace fs = std::filesystem;
using skinmesh::surface::RubResult;
using skinmesh::surface::SurfaceMesh;
using skinmesh::surface::Vec3;

namespace {

const std::string kMoleculeDir = std::string(SKINMESH_SHARED_DIR) + "/data/molecules/";
constexpr double kPi = 3.14159265358979323846;

using skinmesh::test::mesh_atoms;
using skinmesh::test::rub_of;

// A hollow ball of atoms: its skin has an outer shell and one cavity shell.
const RubResult& hollow_rub() {
  static const RubResult surface = [] {
    std::vector<Vec3> centres;
    std::vector<double> radii;
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    const int n = 160;
    for (int i = 0; i < n; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / n;
      const double r = std::sqrt(1.0 - z * z);
      centres.emplace_back(8.0 * r * std::cos(golden * i), 8.0 * r * std::sin(golden * i), 8.0 * z);
      radii.push_back(1.8);
    }
    return mesh_atoms(centres, radii, 0.0);
  }();
  return surface;
}

// Volume enclosed by the shells of a surface mesh: outer shells count positive, cavity shells
// (oriented into the cavity) negative.
double enclosed_volume(const SurfaceMesh& s, bool outer_shells, bool cavity_shells) {
  double six = 0.0;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const bool cavity = s.shells[s.triangle_shell[t]].cavity;
    if ((cavity && !cavity_shells) || (!cavity && !outer_shells)) continue;
    const auto& tri = s.triangles[t];
    six += s.vertices[tri[0]].dot(s.vertices[tri[1]].cross(s.vertices[tri[2]]));
  }
  return six / 6.0;
}

double det_volume(const sv::VolumeMesh& m, std::size_t t) {
  const auto& v = m.tets[t];
  const Vec3& p0 = m.points[v[0]];
  return (m.points[v[1]] - p0).dot((m.points[v[2]] - p0).cross(m.points[v[3]] - p0)) / 6.0;
}

void print_figures(const std::string& name, const sv::VolumeResult& r) {
  const auto& q = r.quality;
  std::cout << std::fixed << std::setprecision(3) << "[volume] " << name << " " << sv::to_string(r.backend)
            << ": " << q.tets << " tets, " << q.vertices << " vertices, " << r.seconds() << " s ("
            << r.seconds_backend << " s backend), dihedral " << q.min_dihedral.min << ".."
            << q.max_dihedral.max << ", radius-edge max " << q.radius_edge.max
            << ", tets <5/<10/<15/>165 deg: " << q.dihedral_below_5 << "/" << q.dihedral_below_10 << "/"
            << q.dihedral_below_15 << "/" << q.dihedral_above_165 << ", volume 1/2/3: "
            << q.region_volume[1] << "/" << q.region_volume[2] << "/" << q.region_volume[3]
            << ", surface exact: " << (r.conformity.surface_exact ? "yes" : "NO") << "\n";
  for (const auto& t : r.targets) {
    std::cout << "[volume]   target " << t.name << " " << t.target << ": worst " << t.achieved
              << (t.met ? " met" : " MISSED") << " (" << t.violating_tets << " tets, "
              << t.violating_at_surface << " at the surface, " << t.violating_all_surface
              << " with all 4 vertices on it)\n";
  }
  for (const auto& w : r.warnings) std::cout << "[volume]   warning: " << w << "\n";
}

// Faces of the mesh whose three vertices are surface points, with the tet and its 4th vertex.
struct SurfaceFace {
  std::array<int, 3> key;
  std::size_t tet;
  int fourth;
  bool operator<(const SurfaceFace& o) const { return std::tie(key, tet) < std::tie(o.key, o.tet); }
};

std::vector<SurfaceFace> surface_faces(const sv::VolumeMesh& m) {
  std::vector<SurfaceFace> faces;
  const int n = static_cast<int>(m.surface_points);
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    for (int f = 0; f < 4; ++f) {
      std::array<int, 3> key{};
      int k = 0;
      bool on_surface = true;
      for (int j = 0; j < 4; ++j) {
        if (j == f) continue;
        key[k++] = m.tets[t][j];
        on_surface = on_surface && m.tets[t][j] < n;
      }
      if (!on_surface) continue;
      std::sort(key.begin(), key.end());
      faces.push_back({key, t, m.tets[t][f]});
    }
  }
  std::sort(faces.begin(), faces.end());
  return faces;
}

// The checks every mesh must pass, recomputed here rather than read from the report.
void check_mesh(const SurfaceMesh& surface, const sv::VolumeResult& r, const sv::VolumeParameters& p) {
  const sv::VolumeMesh& m = r.mesh;
  ASSERT_EQ(m.tets.size(), m.tet_region.size());
  ASSERT_GT(m.tets.size(), 0u);

  // Positive volumes, and the region volumes adding up to the domain's.
  double total = 0.0;
  std::size_t nonpositive = 0;
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    const double v = det_volume(m, t);
    nonpositive += !(v > 0.0);
    total += v;
  }
  EXPECT_EQ(nonpositive, 0u);
  EXPECT_NEAR(total, r.domain.volume, 1e-6 * r.domain.volume);
  const auto& q = r.quality;
  EXPECT_NEAR(q.region_volume[1] + q.region_volume[2] + q.region_volume[3], r.domain.volume,
              1e-6 * r.domain.volume);
  EXPECT_EQ(q.nonpositive_volumes, 0u);

  // The molecular surface, face by face: the surface points are the surface vertices, and
  // every kept triangle is a face of a molecule tet behind it and a solvent/cavity tet in
  // front (side from the geometry of the tet's fourth vertex).
  ASSERT_LE(m.surface_points, m.points.size());
  for (std::size_t i = 0; i < m.surface_points; ++i) {
    ASSERT_EQ(m.points[i], surface.vertices[m.surface_vertex[i]]);
  }
  std::vector<int> point_of_vertex(surface.vertices.size(), -1);
  for (std::size_t i = 0; i < m.surface_points; ++i) point_of_vertex[m.surface_vertex[i]] = static_cast<int>(i);
  const std::vector<SurfaceFace> faces = surface_faces(m);
  std::size_t kept = 0, missing = 0, wrong = 0;
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    const bool cavity = surface.shells[surface.triangle_shell[t]].cavity;
    if (cavity && p.cavities == sv::CavityMode::molecule) continue;
    ++kept;
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) tri[k] = point_of_vertex[surface.triangles[t][k]];
    std::array<int, 3> key = tri;
    std::sort(key.begin(), key.end());
    auto lo = std::lower_bound(faces.begin(), faces.end(), SurfaceFace{key, 0, 0});
    auto hi = lo;
    while (hi != faces.end() && hi->key == key) ++hi;
    if (hi - lo != 2) {
      ++missing;
      continue;
    }
    const Vec3& a = m.points[tri[0]];
    const Vec3 normal = (m.points[tri[1]] - a).cross(m.points[tri[2]] - a);
    const int expected_front =
        cavity && p.cavities == sv::CavityMode::separate ? sv::kRegionCavity : sv::kRegionSolvent;
    for (auto it = lo; it != hi; ++it) {
      const bool front = normal.dot(m.points[it->fourth] - a) > 0.0;
      wrong += m.tet_region[it->tet] != (front ? expected_front : sv::kRegionMolecule);
    }
  }
  EXPECT_EQ(missing, 0u) << "of " << kept << " surface triangles";
  EXPECT_EQ(wrong, 0u);
  EXPECT_TRUE(r.conformity.surface_exact);
  for (const auto& problem : r.conformity.problems) ADD_FAILURE() << problem;
  EXPECT_EQ(r.conformity.triangles_present, kept);

  // Boundary triangles: the kept surface triangles plus the outer boundary.
  std::size_t molecular = 0, outer = 0, cavity_surface = 0;
  for (int b : m.boundary_marker) {
    molecular += b == sv::kBoundaryMolecularSurface;
    outer += b == sv::kBoundaryOuter;
    cavity_surface += b == sv::kBoundaryCavitySurface;
  }
  EXPECT_EQ(molecular + cavity_surface, kept);
  EXPECT_GT(outer, 0u);

  // The report must tell the truth about the targets: recompute the worst values.
  double worst_radius_edge = 0.0, worst_dihedral = 180.0;
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    worst_radius_edge = std::max(worst_radius_edge, r.tet_quality.radius_edge[t]);
    worst_dihedral = std::min(worst_dihedral, r.tet_quality.min_dihedral[t]);
  }
  bool radius_edge_reported = false, dihedral_reported = false;
  for (const auto& target : r.targets) {
    if (target.name == "radius_edge") {
      radius_edge_reported = true;
      EXPECT_DOUBLE_EQ(target.achieved, worst_radius_edge);
      EXPECT_EQ(target.met, worst_radius_edge <= p.radius_edge * (1 + 1e-9));
      EXPECT_EQ(target.met, target.violating_tets == 0);
    } else if (target.name == "min_dihedral") {
      dihedral_reported = true;
      EXPECT_DOUBLE_EQ(target.achieved, worst_dihedral);
      EXPECT_EQ(target.met, worst_dihedral >= p.min_dihedral * (1 - 1e-9));
      EXPECT_EQ(target.met, target.violating_tets == 0);
    }
  }
  EXPECT_TRUE(radius_edge_reported);
  EXPECT_EQ(dihedral_reported, p.min_dihedral > 0.0);
  // And the per-tet figures match an independent computation on a sample of tets.
  for (std::size_t t = 0; t < m.tets.size(); t += 997) {
    const auto& v = m.tets[t];
    std::array<Vec3, 4> c = {m.points[v[0]], m.points[v[1]], m.points[v[2]], m.points[v[3]]};
    double smallest = 180.0;
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) {
        // Dihedral angle at edge ij between the faces through the two other vertices.
        std::vector<int> others;
        for (int x = 0; x < 4; ++x) {
          if (x != i && x != j) others.push_back(x);
        }
        const Vec3 e = (c[j] - c[i]).normalized();
        Vec3 u = c[others[0]] - c[i], w = c[others[1]] - c[i];
        u -= u.dot(e) * e;
        w -= w.dot(e) * e;
        smallest = std::min(smallest, std::acos(std::clamp(u.normalized().dot(w.normalized()), -1.0, 1.0)) * 180.0 / kPi);
      }
    }
    EXPECT_NEAR(r.tet_quality.min_dihedral[t], smallest, 1e-6);
  }
}

sv::VolumeParameters with_backend(sv::Backend backend) {
  sv::VolumeParameters p;
  p.backend = backend;
  return p;
}

// The same with CGAL's optimizers cut short, for tests about the domain rather than quality.
sv::VolumeParameters quick(sv::Backend backend) {
  sv::VolumeParameters p = with_backend(backend);
  p.cgal_optimizer_seconds = 5.0;
  return p;
}

// Every backend of the table.
std::vector<sv::Backend> all_backends() {
  std::vector<sv::Backend> ids;
  for (const sv::BackendInfo& info : sv::backends()) ids.push_back(info.id);
  return ids;
}

class BothBackends : public ::testing::TestWithParam<sv::Backend> {};

TEST_P(BothBackends, BornIonVolumes) {
  // One atom of radius 3 A with probe 0: the skin is the sphere of radius 3.
  const RubResult& rub = rub_of("born-ion.pqr", 0.0);
  const SurfaceMesh& surface = rub.mesh;
  const sv::VolumeParameters p = with_backend(GetParam());
  const sv::VolumeResult r = sv::mesh_volume(rub, p);
  print_figures("born-ion", r);
  check_mesh(surface, r, p);
  const double sphere = 4.0 / 3.0 * kPi * 27.0;
  const double enclosed = enclosed_volume(surface, true, true);
  EXPECT_NEAR(enclosed, sphere, 0.02 * sphere);
  EXPECT_NEAR(r.quality.region_volume[sv::kRegionMolecule], enclosed, 0.01 * enclosed);
  EXPECT_EQ(r.quality.region_tets[sv::kRegionCavity], 0u);
  // Default outer boundary: a sphere at least 3 molecule radii and 20 A from the surface.
  EXPECT_GE(r.domain.radius, 3.0 * r.domain.molecule_radius);
  EXPECT_GE(r.domain.min_clearance, 20.0 - 1e-9);
}

TEST_P(BothBackends, CavityModes) {
  const RubResult& rub = hollow_rub();
  const SurfaceMesh& surface = rub.mesh;
  ASSERT_EQ(surface.shells.size(), 2u);
  const double body = enclosed_volume(surface, true, true);     // outer minus cavity
  const double cavity = -enclosed_volume(surface, false, true);  // cavity shells are inward
  ASSERT_GT(cavity, 10.0);
  for (sv::CavityMode mode : {sv::CavityMode::separate, sv::CavityMode::solvent, sv::CavityMode::molecule}) {
    SCOPED_TRACE(sv::to_string(mode));
    sv::VolumeParameters p = quick(GetParam());
    p.cavities = mode;
    const sv::VolumeResult r = sv::mesh_volume(rub, p);
    print_figures(std::string("hollow ball, cavities ") + sv::to_string(mode), r);
    check_mesh(surface, r, p);
    const auto& v = r.quality.region_volume;
    switch (mode) {
      case sv::CavityMode::separate:
        EXPECT_NEAR(v[sv::kRegionMolecule], body, 1e-6 * body);
        EXPECT_NEAR(v[sv::kRegionCavity], cavity, 1e-6 * cavity);
        break;
      case sv::CavityMode::solvent:
        EXPECT_NEAR(v[sv::kRegionMolecule], body, 1e-6 * body);
        EXPECT_EQ(r.quality.region_tets[sv::kRegionCavity], 0u);
        break;
      case sv::CavityMode::molecule:
        EXPECT_NEAR(v[sv::kRegionMolecule], body + cavity, 1e-6 * (body + cavity));
        EXPECT_EQ(r.quality.region_tets[sv::kRegionCavity], 0u);
        EXPECT_EQ(r.mesh.surface_points, static_cast<std::size_t>(std::count_if(
                                             surface.vertex_shell.begin(), surface.vertex_shell.end(),
                                             [&](int s) { return !surface.shells[s].cavity; })));
        break;
    }
  }
}

TEST_P(BothBackends, BoxAndMargin) {
  // gmsh 4.8's HXT has to recover the box's facets (its squares' corners are co-circular, so
  // the Delaunay tetrahedralization may take the other diagonal) and crashes doing so: the
  // parameters refuse the box for gmsh (checked here).
  if (GetParam() == sv::Backend::gmsh) {
    sv::VolumeParameters p = quick(GetParam());
    p.outer_shape = sv::OuterShape::box;
    p.margin = 8.0;
    EXPECT_THROW(sv::mesh_volume(rub_of("gly.pqr"), p), std::invalid_argument);
    GTEST_SKIP() << "gmsh 4.8 HXT crashes recovering the box's facets: the box is refused for gmsh";
  }
  const RubResult& rub = rub_of("gly.pqr");
  const SurfaceMesh& surface = rub.mesh;
  sv::VolumeParameters p = quick(GetParam());
  p.outer_shape = sv::OuterShape::box;
  p.margin = 8.0;
  const sv::VolumeResult r = sv::mesh_volume(rub, p);
  print_figures("gly in a box", r);
  check_mesh(surface, r, p);
  const Vec3 size = r.domain.box_max - r.domain.box_min;
  EXPECT_NEAR(r.domain.volume, size.x() * size.y() * size.z(), 1e-9 * r.domain.volume);
  EXPECT_NEAR(r.domain.min_clearance, 8.0, 1e-9);
}

TEST_P(BothBackends, Grading) {
  // Tets far from the molecule are much larger than those at its surface.
  const RubResult& rub = rub_of("gly.pqr");
  const sv::VolumeParameters p = quick(GetParam());
  const sv::VolumeResult r = sv::mesh_volume(rub, p);
  double near_sum = 0.0, far_sum = 0.0;
  std::size_t near_count = 0, far_count = 0;
  for (std::size_t t = 0; t < r.mesh.tets.size(); ++t) {
    Vec3 c = Vec3::Zero();
    for (int v : r.mesh.tets[t]) c += r.mesh.points[v] / 4.0;
    const double d = (c - r.domain.centre).norm() - r.domain.molecule_radius;
    if (d < 2.0) {
      near_sum += r.tet_quality.volume[t];
      ++near_count;
    } else if (d > 15.0) {
      far_sum += r.tet_quality.volume[t];
      ++far_count;
    }
  }
  ASSERT_GT(near_count, 0u);
  ASSERT_GT(far_count, 0u);
  EXPECT_GT(far_sum / far_count, 20.0 * near_sum / near_count);
}

INSTANTIATE_TEST_SUITE_P(Volume, BothBackends, ::testing::ValuesIn(all_backends()),
                         [](const auto& test_info) { return std::string(sv::to_string(test_info.param)); });

// Both backends on the project's molecules at the default targets.
class Molecules : public ::testing::TestWithParam<std::tuple<std::string, sv::Backend>> {};

TEST_P(Molecules, ExactSurfaceAndHonestReport) {
  const auto& [file, backend] = GetParam();
  const RubResult& rub = rub_of(file);
  const SurfaceMesh& surface = rub.mesh;
  const sv::VolumeParameters p = with_backend(backend);
  const sv::VolumeResult r = sv::mesh_volume(rub, p);
  print_figures(file, r);
  check_mesh(surface, r, p);
}

INSTANTIATE_TEST_SUITE_P(
    Volume, Molecules,
    ::testing::Combine(::testing::Values("gly.pqr", "membrane-helix.pqr", "1hpv.pdb", "2lzt.pqr"),
                       ::testing::ValuesIn(all_backends())),
    [](const auto& test_info) {
      std::string name = std::get<0>(test_info.param);
      name = name.substr(0, name.find('.'));
      std::replace(name.begin(), name.end(), '-', '_');
      return name + "_" + sv::to_string(std::get<1>(test_info.param));
    });

// Two copies of the born-ion sphere overlapping: every triangle of one crosses the other.
RubResult overlapping_spheres() {
  RubResult rub = rub_of("born-ion.pqr", 0.0);
  SurfaceMesh& surface = rub.mesh;
  const int n = static_cast<int>(surface.vertices.size());
  const std::size_t triangles = surface.triangles.size();
  for (int v = 0; v < n; ++v) {
    surface.vertices.push_back(surface.vertices[v] + Vec3(1.5, 0.3, 0.2));
    surface.normals.push_back(surface.normals[v]);
    surface.local_length_scale.push_back(surface.local_length_scale[v]);
    surface.vertex_shell.push_back(1);
  }
  for (std::size_t t = 0; t < triangles; ++t) {
    const auto& tri = surface.triangles[t];
    surface.triangles.push_back({tri[0] + n, tri[1] + n, tri[2] + n});
    surface.triangle_shell.push_back(1);
  }
  surface.shells.push_back(surface.shells[0]);
  return rub;
}

TEST(VolumeTetgen, SelfIntersectingSurfaceIsReportedNotCrashed) {
  const RubResult rub = overlapping_spheres();
  const SurfaceMesh& surface = rub.mesh;
  try {
    sv::mesh_volume(rub, with_backend(sv::Backend::tetgen));
    FAIL() << "a self-intersecting surface was meshed";
  } catch (const sv::VolumeError& e) {
    std::cout << "[volume] self-intersecting surface: " << e.what() << "\n";
    EXPECT_NE(std::string(e.what()).find("TetGen"), std::string::npos);
    EXPECT_FALSE(e.offending_triangles().empty());
    for (int t : e.offending_triangles()) {
      EXPECT_GE(t, 0);
      EXPECT_LT(static_cast<std::size_t>(t), surface.triangles.size());
    }
  }
}

TEST(VolumeGmsh, SelfIntersectingSurfaceIsReportedNotCrashed) {
  const RubResult rub = overlapping_spheres();
  try {
    sv::mesh_volume(rub, with_backend(sv::Backend::gmsh));
    FAIL() << "a self-intersecting surface was meshed";
  } catch (const sv::VolumeError& e) {
    std::cout << "[volume] self-intersecting surface, gmsh: " << e.what() << "\n";
    EXPECT_NE(std::string(e.what()).find("gmsh"), std::string::npos);
    // gmsh crashes on it; the stage names the intersecting triangles.
    EXPECT_FALSE(e.offending_triangles().empty());
    for (int t : e.offending_triangles()) {
      EXPECT_GE(t, 0);
      EXPECT_LT(static_cast<std::size_t>(t), rub.mesh.triangles.size());
    }
  }
}

TEST(VolumeBackends, TableListsEachBackendOnceByName) {
  const std::vector<sv::BackendInfo>& table = sv::backends();
  ASSERT_GE(table.size(), 3u);
  std::set<std::string> names;
  std::set<int> ids;
  for (const sv::BackendInfo& info : table) {
    SCOPED_TRACE(info.name);
    EXPECT_TRUE(names.insert(info.name).second) << "name twice";
    EXPECT_TRUE(ids.insert(static_cast<int>(info.id)).second) << "id twice";
    EXPECT_STREQ(sv::to_string(info.id), info.name);
    EXPECT_EQ(sv::backend_from_string(info.name), info.id);
    EXPECT_EQ(&sv::backend_info(info.id), &info);
    EXPECT_GT(std::string(info.description).size(), 10u);
  }
  for (const char* name : {"tetgen", "cgal", "gmsh"}) EXPECT_EQ(names.count(name), 1u) << name;
  EXPECT_EQ(sv::backend_names().rfind("tetgen, cgal, gmsh", 0), 0u) << sv::backend_names();
  EXPECT_EQ(sv::VolumeParameters{}.backend, sv::Backend::rub);
}

TEST(VolumeBackends, UnknownNameIsRejectedWithTheValidNames) {
  for (const char* name : {"TetGen", "hxt", "", "tetgen "}) {
    try {
      sv::backend_from_string(name);
      ADD_FAILURE() << "accepted '" << name << "'";
    } catch (const std::invalid_argument& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(std::string("'") + name + "'"), std::string::npos) << message;
      for (const sv::BackendInfo& info : sv::backends()) EXPECT_NE(message.find(info.name), std::string::npos);
    }
  }
}

TEST(VolumeParameters, Validation) {
  const RubResult& rub = rub_of("born-ion.pqr", 0.0);
  auto rejects = [&](auto change) {
    sv::VolumeParameters p;
    change(p);
    EXPECT_THROW(sv::mesh_volume(rub, p), std::invalid_argument);
  };
  rejects([](sv::VolumeParameters& p) { p.radius_edge = 0.9; });
  rejects([](sv::VolumeParameters& p) { p.min_dihedral = -1.0; });
  rejects([](sv::VolumeParameters& p) { p.min_dihedral = 75.0; });
  rejects([](sv::VolumeParameters& p) { p.max_volume = -1.0; });
  rejects([](sv::VolumeParameters& p) { p.grading = -0.1; });
  rejects([](sv::VolumeParameters& p) { p.margin = -5.0; });
  rejects([](sv::VolumeParameters& p) { p.tetgen_switches = "r"; });
  rejects([](sv::VolumeParameters& p) { p.tetgen_switches = "o2"; });
  rejects([](sv::VolumeParameters& p) { p.tetgen_max_dihedral = 60.0; });
  rejects([](sv::VolumeParameters& p) { p.gmsh_optimize_threshold = 1.0; });
  rejects([](sv::VolumeParameters& p) { p.gmsh_optimize_threshold = -0.1; });
  rejects([](sv::VolumeParameters& p) { p.gmsh_threads = 0; });
}

TEST(VolumeTetgen, MaxVolumeAndSteinerOption) {
  const RubResult& rub = rub_of("born-ion.pqr", 0.0);
  const SurfaceMesh& surface = rub.mesh;
  sv::VolumeParameters p;
  p.backend = sv::Backend::tetgen;
  p.max_volume = 20.0;
  const sv::VolumeResult r = sv::mesh_volume(rub, p);
  print_figures("born-ion, max volume 20", r);
  check_mesh(surface, r, p);
  // TetGen cannot split the kept boundary triangles, so tets resting on them may stay above
  // the bound; the report must then say by how much.
  const auto bound = std::find_if(r.targets.begin(), r.targets.end(),
                                  [](const sv::TargetCheck& c) { return c.name == "max_volume"; });
  ASSERT_NE(bound, r.targets.end());
  EXPECT_DOUBLE_EQ(bound->achieved, r.quality.volume.max);
  EXPECT_EQ(bound->met, r.quality.volume.max <= 20.0 * (1 + 1e-9));
  std::size_t above = 0;
  for (double v : r.tet_quality.volume) above += v > 20.0 * (1 + 1e-9);
  EXPECT_EQ(bound->violating_tets, above);
  EXPECT_LT(above, r.mesh.tets.size() / 100);
  // With Steiner points allowed the surface may be split: the report must say so.
  sv::VolumeParameters steiner;
  steiner.backend = sv::Backend::tetgen;
  steiner.allow_surface_steiner = true;
  const sv::VolumeResult s = sv::mesh_volume(rub, steiner);
  print_figures("born-ion, surface Steiner points allowed", s);
  EXPECT_EQ(s.conformity.surface_exact, s.conformity.problems.empty());
  EXPECT_NEAR(s.quality.total_volume, s.domain.volume, 1e-6 * s.domain.volume);
}

// ---------------------------------------------------------------------------------------------
// Writers, read back.

struct MshContents {
  std::map<int, std::pair<int, std::string>> names;  // tag -> (dim, name); tags per dim
  std::map<std::pair<int, int>, int> entity_physical;  // (dim, entity) -> physical tag
  std::size_t nodes = 0;
  std::vector<std::array<double, 3>> coordinates;
  std::map<int, std::size_t> tets_per_physical, triangles_per_physical;
  std::vector<std::array<int, 4>> tets;  // 0-based
};

// A small Gmsh 4.1 ASCII reader: just what the writer puts in.
MshContents read_msh(const std::string& path) {
  std::ifstream in(path);
  MshContents c;
  std::string section;
  while (in >> section) {
    if (section == "$MeshFormat") {
      std::string version;
      int type = 0, size = 0;
      in >> version >> type >> size;
      EXPECT_EQ(version, "4.1");
      EXPECT_EQ(type, 0);
    } else if (section == "$PhysicalNames") {
      int n = 0;
      in >> n;
      for (int i = 0; i < n; ++i) {
        int dim = 0, tag = 0;
        std::string name;
        in >> dim >> tag >> std::quoted(name);
        c.names[dim * 100 + tag] = {dim, name};
      }
    } else if (section == "$Entities") {
      std::size_t points = 0, curves = 0, surfaces = 0, volumes = 0;
      in >> points >> curves >> surfaces >> volumes;
      EXPECT_EQ(points + curves, 0u);
      for (std::size_t i = 0; i < surfaces + volumes; ++i) {
        int tag = 0;
        double box[6];
        std::size_t physicals = 0, bounding = 0;
        in >> tag;
        for (double& b : box) in >> b;
        in >> physicals;
        EXPECT_EQ(physicals, 1u);
        int physical = 0;
        in >> physical;
        in >> bounding;
        for (std::size_t k = 0; k < bounding; ++k) {
          int s = 0;
          in >> s;
        }
        c.entity_physical[{i < surfaces ? 2 : 3, tag}] = physical;
      }
    } else if (section == "$Nodes") {
      std::size_t blocks = 0, n = 0, lo = 0, hi = 0;
      in >> blocks >> n >> lo >> hi;
      c.nodes = n;
      for (std::size_t b = 0; b < blocks; ++b) {
        int dim = 0, tag = 0, parametric = 0;
        std::size_t count = 0;
        in >> dim >> tag >> parametric >> count;
        std::vector<std::size_t> tags(count);
        for (auto& t : tags) in >> t;
        for (std::size_t i = 0; i < count; ++i) {
          std::array<double, 3> p{};
          in >> p[0] >> p[1] >> p[2];
          EXPECT_EQ(tags[i], c.coordinates.size() + 1);
          c.coordinates.push_back(p);
        }
      }
    } else if (section == "$Elements") {
      std::size_t blocks = 0, n = 0, lo = 0, hi = 0;
      in >> blocks >> n >> lo >> hi;
      for (std::size_t b = 0; b < blocks; ++b) {
        int dim = 0, tag = 0, type = 0;
        std::size_t count = 0;
        in >> dim >> tag >> type >> count;
        const int physical = c.entity_physical.at({dim, tag});
        const int nodes = type == 4 ? 4 : 3;
        EXPECT_TRUE(type == 4 || type == 2);
        for (std::size_t i = 0; i < count; ++i) {
          std::size_t element = 0;
          in >> element;
          std::array<int, 4> v{};
          for (int k = 0; k < nodes; ++k) {
            in >> v[k];
            --v[k];
          }
          if (type == 4) {
            ++c.tets_per_physical[physical];
            c.tets.push_back(v);
          } else {
            ++c.triangles_per_physical[physical];
          }
        }
      }
    }
  }
  return c;
}

std::map<int, std::size_t> count_markers(const std::vector<int>& markers) {
  std::map<int, std::size_t> counts;
  for (int m : markers) ++counts[m];
  return counts;
}

TEST(VolumeWriters, RoundTrip) {
  const RubResult& rub = rub_of("gly.pqr");
  const sv::VolumeResult r = sv::mesh_volume(rub);
  const skinmesh::io::TetMeshData data = sv::to_tet_mesh_data(r);
  const fs::path dir = fs::temp_directory_path() / ("skinmesh_volume_" + std::to_string(::getpid()));
  fs::create_directories(dir);

  const std::vector<std::string> written = skinmesh::io::write_volume_mesh((dir / "gly.vtu").string(), data);
  ASSERT_EQ(written.size(), 2u);
  EXPECT_EQ(written[1], (dir / "gly.boundary.vtp").string());
  skinmesh::io::write_volume_mesh((dir / "gly.msh").string(), data);
  skinmesh::io::write_volume_mesh((dir / "gly.mesh").string(), data);
  // Nothing else in the folder: the temporary files were renamed.
  std::set<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir)) files.insert(entry.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"gly.vtu", "gly.boundary.vtp", "gly.msh", "gly.mesh"}));

  // .vtu through VTK's reader.
  vtkNew<vtkXMLUnstructuredGridReader> grid_reader;
  grid_reader->SetFileName((dir / "gly.vtu").c_str());
  grid_reader->Update();
  vtkUnstructuredGrid* grid = grid_reader->GetOutput();
  ASSERT_EQ(grid->GetNumberOfPoints(), static_cast<vtkIdType>(data.points.size()));
  ASSERT_EQ(grid->GetNumberOfCells(), static_cast<vtkIdType>(data.tets.size()));
  EXPECT_EQ(grid->GetCellType(0), VTK_TETRA);
  auto* region = vtkIntArray::SafeDownCast(grid->GetCellData()->GetArray("region"));
  ASSERT_NE(region, nullptr);
  EXPECT_EQ(region->GetDataTypeSize(), 4);
  std::vector<int> regions(data.tets.size());
  for (vtkIdType i = 0; i < region->GetNumberOfValues(); ++i) regions[i] = region->GetValue(i);
  EXPECT_EQ(regions, data.tet_region);
  for (const char* name : {"min_dihedral", "max_dihedral", "radius_edge"}) {
    ASSERT_NE(grid->GetCellData()->GetArray(name), nullptr) << name;
  }
  double p[3];
  grid->GetPoint(7, p);
  EXPECT_EQ(p[0], data.points[7][0]);
  EXPECT_EQ(p[2], data.points[7][2]);

  // .boundary.vtp over the same points.
  vtkNew<vtkXMLPolyDataReader> poly_reader;
  poly_reader->SetFileName((dir / "gly.boundary.vtp").c_str());
  poly_reader->Update();
  vtkPolyData* poly = poly_reader->GetOutput();
  ASSERT_EQ(poly->GetNumberOfPoints(), static_cast<vtkIdType>(data.points.size()));
  ASSERT_EQ(poly->GetNumberOfCells(), static_cast<vtkIdType>(data.triangles.size()));
  auto* boundary = vtkIntArray::SafeDownCast(poly->GetCellData()->GetArray("boundary"));
  ASSERT_NE(boundary, nullptr);
  std::vector<int> markers(data.triangles.size());
  for (vtkIdType i = 0; i < boundary->GetNumberOfValues(); ++i) markers[i] = boundary->GetValue(i);
  EXPECT_EQ(markers, data.triangle_boundary);

  // .msh through the small reader above.
  const MshContents msh = read_msh((dir / "gly.msh").string());
  EXPECT_EQ(msh.nodes, data.points.size());
  ASSERT_EQ(msh.coordinates.size(), data.points.size());
  EXPECT_EQ(msh.coordinates[11], data.points[11]);  // round-trip number formatting
  EXPECT_EQ(msh.tets_per_physical, count_markers(data.tet_region));
  EXPECT_EQ(msh.triangles_per_physical, count_markers(data.triangle_boundary));
  EXPECT_EQ(msh.names.at(300 + 1).second, "molecule");
  EXPECT_EQ(msh.names.at(300 + 2).second, "solvent");
  EXPECT_EQ(msh.names.at(200 + 1).second, "molecular_surface");
  EXPECT_EQ(msh.names.at(200 + 2).second, "outer_boundary");
  std::multiset<std::array<int, 4>> written_tets(data.tets.begin(), data.tets.end());
  std::multiset<std::array<int, 4>> read_tets(msh.tets.begin(), msh.tets.end());
  EXPECT_TRUE(written_tets == read_tets);

  // .mesh: section counts and references.
  std::ifstream medit(dir / "gly.mesh");
  std::string word;
  std::map<std::string, std::size_t> counts;
  std::map<int, std::size_t> tet_refs;
  while (medit >> word) {
    if (word == "Vertices" || word == "Triangles" || word == "Tetrahedra") {
      std::size_t n = 0;
      medit >> n;
      counts[word] = n;
      const int per = word == "Vertices" ? 4 : word == "Triangles" ? 4 : 5;
      for (std::size_t i = 0; i < n; ++i) {
        double value = 0;
        for (int k = 0; k < per; ++k) medit >> value;
        if (word == "Tetrahedra") ++tet_refs[static_cast<int>(value)];
      }
    }
  }
  EXPECT_EQ(counts["Vertices"], data.points.size());
  EXPECT_EQ(counts["Triangles"], data.triangles.size());
  EXPECT_EQ(counts["Tetrahedra"], data.tets.size());
  EXPECT_EQ(tet_refs, count_markers(data.tet_region));

  // A bad mesh is refused before anything is written, and an unknown extension too.
  skinmesh::io::TetMeshData bad = data;
  bad.tet_region[0] = 0;
  EXPECT_THROW(skinmesh::io::write_volume_mesh((dir / "bad.msh").string(), bad), std::invalid_argument);
  EXPECT_THROW(skinmesh::io::write_volume_mesh((dir / "gly.xyz").string(), data), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "bad.msh"));
  fs::remove_all(dir);
}

TEST(VolumeWriters, HistogramSvg) {
  const fs::path path = fs::temp_directory_path() / ("skinmesh_histogram_" + std::to_string(::getpid()) + ".svg");
  skinmesh::io::write_histogram_svg(path.string(), "Dihedral angles", "degrees", 0.0, 180.0,
                                    {{"tetgen", "#1f77b4", {0, 5, 100, 20, 1}},
                                     {"cgal", "#d62728", {1, 0, 50, 50, 0}}});
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string svg = text.str();
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  std::size_t polylines = 0;
  for (std::size_t at = svg.find("<polyline"); at != std::string::npos; at = svg.find("<polyline", at + 1)) ++polylines;
  EXPECT_EQ(polylines, 2u);
  EXPECT_NE(svg.find(">tetgen<"), std::string::npos);
  EXPECT_NE(svg.find(">cgal<"), std::string::npos);
  EXPECT_THROW(skinmesh::io::write_histogram_svg(path.string(), "t", "x", 0, 1, {{"a", "red", {1, 2}}, {"b", "blue", {1}}}),
               std::invalid_argument);
  fs::remove(path);
}

}  // namespace
