// Tests of compute_topology: Betti numbers of the skin body and its shells (components of the
// skin surface), on constructed configurations with known topology, on the shared molecules, and
// against CGAL::Skin_surface_3's mesh (isotopic to the skin) of the same balls.
#include <gtest/gtest.h>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/Skin_surface_3.h>
#include <CGAL/Skin_surface_traits_3.h>
#include <CGAL/mesh_skin_surface_3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "skinmesh/surface/skin_model.hpp"
#include "test_atoms.hpp"
#include "skinmesh/surface/topology.hpp"

using skinmesh::surface::compute_topology;
using skinmesh::surface::Shell;
using skinmesh::surface::SkinModel;
using skinmesh::surface::SkinParameters;
using skinmesh::surface::SkinTopology;
using skinmesh::surface::Vec3;

namespace {

const std::string kMoleculeDir = std::string(SKINMESH_SHARED_DIR) + "/data/molecules/";
constexpr double kSqrt2 = 1.41421356237309504880;

using skinmesh_test::Atoms;
using skinmesh_test::is_water;
using skinmesh_test::read_pqr;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(' ');
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(' ');
  return s.substr(b, e - b + 1);
}

// Minimal PDB reader (fixed columns), Bondi radii by element; waters and alternate locations
// other than ' '/'A' dropped, first model only.
Atoms read_pdb(const std::string& path) {
  static const std::map<std::string, double> bondi = {{"H", 1.20}, {"C", 1.70}, {"N", 1.55}, {"O", 1.52},
                                                      {"S", 1.80}, {"P", 1.80}, {"F", 1.47}, {"CL", 1.75},
                                                      {"BR", 1.85}, {"I", 1.98}, {"SE", 1.90}};
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  Atoms atoms;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("ENDMDL", 0) == 0) break;
    if (line.rfind("ATOM  ", 0) != 0 && line.rfind("HETATM", 0) != 0) continue;
    if (line.size() < 54) continue;
    if (is_water(trim(line.substr(17, 3)))) continue;
    const char alt = line[16];
    if (alt != ' ' && alt != 'A') continue;
    std::string el = line.size() >= 78 ? trim(line.substr(76, 2)) : "";
    if (el.empty() || !std::isalpha(static_cast<unsigned char>(el[0]))) {
      const std::string name = line.substr(12, 4);
      el = (name[0] == ' ' || std::isdigit(static_cast<unsigned char>(name[0]))) ? std::string(1, name[1])
                                                                                  : std::string(1, name[0]);
    }
    std::transform(el.begin(), el.end(), el.begin(), [](unsigned char ch) { return std::toupper(ch); });
    const auto it = bondi.find(el);
    atoms.centers.emplace_back(std::stod(line.substr(30, 8)), std::stod(line.substr(38, 8)),
                               std::stod(line.substr(46, 8)));
    atoms.radii.push_back(it != bondi.end() ? it->second : 1.8);
  }
  if (atoms.centers.empty()) throw std::runtime_error("no atoms in " + path);
  return atoms;
}

Atoms read_molecule(const std::string& name) {
  const std::string path = kMoleculeDir + name;
  if (name.size() > 4 && name.substr(name.size() - 4) == ".pdb") return read_pdb(path);
  return read_pqr(path);
}

SkinModel make_model(const Atoms& a, double probe, double s) {
  SkinParameters p;
  p.probe = probe;
  p.shrink = s;
  return SkinModel(a.centers, a.radii, p);
}

// Checks every shell's seed and the bookkeeping that must hold for any input.
void check_shells(const SkinModel& m, const SkinTopology& t, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_GE(t.b0, 1);
  // b1 is derived (b0 + b2 - chi), so only its range says something about the counts behind
  // it: no fewer than none, no more than the independent cycles of the complex's edges.
  const long cycle_rank = static_cast<long>(t.complex_counts[1]) - static_cast<long>(t.complex_counts[0]) + t.b0;
  EXPECT_GE(t.b1, 0) << "chi exceeds components plus cavities";
  EXPECT_LE(t.b1, cycle_rank) << "more tunnels than independent edge cycles";
  ASSERT_EQ(t.shells.size(), static_cast<std::size_t>(t.b0 + t.b2));
  EXPECT_LE(t.complex_counts[0], m.num_balls() - m.hidden_balls());
  EXPECT_LE(t.complex_counts[1], m.num_cells(1));
  EXPECT_LE(t.complex_counts[2], m.num_cells(2));
  EXPECT_LE(t.complex_counts[3], m.num_cells(3));
  int cavities = 0;
  std::vector<int> outer_of_body(t.b0, 0);
  std::set<int> cavity_components;
  for (std::size_t i = 0; i < t.shells.size(); ++i) {
    const Shell& sh = t.shells[i];
    ASSERT_GE(sh.body_component, 0);
    ASSERT_LT(sh.body_component, t.b0);
    if (sh.cavity) {
      ++cavities;
      EXPECT_GT(sh.complement_component, 0);
      EXPECT_TRUE(cavity_components.insert(sh.complement_component).second) << "two cavity shells of one cavity";
    } else {
      ++outer_of_body[sh.body_component];
    }
    // the seed is on the skin, in its cell
    const double f = m.value(sh.seed);
    const double g = m.gradient(sh.seed).norm();
    EXPECT_LT(std::abs(f) / g, 1e-9) << "shell " << i << " seed " << sh.seed.transpose();
    ASSERT_GE(sh.seed_cell, 0);
    ASSERT_LT(sh.seed_cell, static_cast<int>(m.num_cells()));
    EXPECT_TRUE(m.cell_contains(sh.seed_cell, sh.seed, 1e-9)) << "shell " << i;
    EXPECT_LT(std::abs(m.value(sh.seed, sh.seed_cell)) / g, 1e-9);
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_GT((t.shells[j].seed - sh.seed).norm(), 1e-6) << "shells " << j << " and " << i << " share a seed";
  }
  EXPECT_EQ(cavities, t.b2);
  for (int b = 0; b < t.b0; ++b) EXPECT_EQ(outer_of_body[b], 1) << "body component " << b;
}

std::string betti(const SkinTopology& t) {
  std::ostringstream o;
  o << "b0=" << t.b0 << " b1=" << t.b1 << " b2=" << t.b2 << " shells=" << t.shells.size() << " alpha complex "
    << t.complex_counts[0] << "/" << t.complex_counts[1] << "/" << t.complex_counts[2] << "/"
    << t.complex_counts[3];
  return o.str();
}

// ---------------------------------------------------------------------------------------------
// CGAL's skin surface mesh of the same balls. Skin_surface_3 with grow_balls = true divides the
// given weights by the shrink factor (Skin_surface_base_3.h: weight()/shrink_factor()); we pass
// our skin ball weights R^2 = 2 (r + probe)^2 directly with grow_balls = false, so the balls are
// identical for every s. (For s = 1/2 this equals weight (r + probe)^2 with grow_balls = true.)
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalTraits = CGAL::Skin_surface_traits_3<K>;
using CgalSkin = CGAL::Skin_surface_3<CgalTraits>;
using Polyhedron = CGAL::Polyhedron_3<K>;

struct CgalMesh {
  bool closed = false;
  bool triangles = false;
  std::size_t vertices = 0, faces = 0;
  int components = 0;
  std::vector<long> euler;     // per component
  std::vector<double> volume;  // signed, per component
  long total_euler = 0;
  std::vector<K::Triangle_3> tris;
  std::vector<int> tri_component;
  double seconds = 0;
};

CgalMesh cgal_mesh(const Atoms& a, double probe, double s) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<CgalSkin::Weighted_point> wp;
  for (std::size_t i = 0; i < a.centers.size(); ++i) {
    const double r = a.radii[i] + probe;
    if (r <= 0) continue;
    wp.emplace_back(K::Point_3(a.centers[i].x(), a.centers[i].y(), a.centers[i].z()), 2.0 * r * r);
  }
  CgalSkin skin(wp.begin(), wp.end(), s, /*grow_balls=*/false);
  Polyhedron P;
  CGAL::mesh_skin_surface_3(skin, P);
  CgalMesh out;
  out.closed = P.is_closed();
  out.triangles = P.is_pure_triangle();
  out.vertices = P.size_of_vertices();
  out.faces = P.size_of_facets();
  std::unordered_map<const void*, int> vid;
  int n = 0;
  for (auto v = P.vertices_begin(); v != P.vertices_end(); ++v) vid[&*v] = n++;
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (auto h = P.halfedges_begin(); h != P.halfedges_end(); ++h) {
    const int u = find(vid[&*h->vertex()]), w = find(vid[&*h->opposite()->vertex()]);
    if (u != w) parent[u] = w;
  }
  std::map<int, int> comp_of_root;
  for (int i = 0; i < n; ++i) comp_of_root.emplace(find(i), static_cast<int>(comp_of_root.size()));
  out.components = static_cast<int>(comp_of_root.size());
  std::vector<long> V(out.components, 0), E(out.components, 0), F(out.components, 0);
  out.volume.assign(out.components, 0.0);
  for (int i = 0; i < n; ++i) ++V[comp_of_root[find(i)]];
  for (auto e = P.edges_begin(); e != P.edges_end(); ++e) ++E[comp_of_root[find(vid[&*e->vertex()])]];
  // signed volume relative to a point near the mesh, to keep rounding small
  K::Point_3 o = P.vertices_begin()->point();
  for (auto f = P.facets_begin(); f != P.facets_end(); ++f) {
    auto h = f->facet_begin();
    const int c = comp_of_root[find(vid[&*h->vertex()])];
    ++F[c];
    std::vector<K::Point_3> poly;
    do {
      poly.push_back(h->vertex()->point());
    } while (++h != f->facet_begin());
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      const K::Vector_3 a0 = poly[0] - o, a1 = poly[k] - o, a2 = poly[k + 1] - o;
      out.volume[c] += CGAL::scalar_product(a0, CGAL::cross_product(a1, a2)) / 6.0;
      out.tris.emplace_back(poly[0], poly[k], poly[k + 1]);
      out.tri_component.push_back(c);
    }
  }
  out.euler.resize(out.components);
  for (int c = 0; c < out.components; ++c) {
    out.euler[c] = V[c] - E[c] + F[c];
    out.total_euler += out.euler[c];
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

// Compares compute_topology with CGAL's mesh: number of components, total Euler characteristic
// 2 chi(body), each shell's seed on a different CGAL component, cavity shells bounding components
// oriented opposite to outer shells.
void compare_with_cgal(const Atoms& a, double probe, double s, const std::string& name) {
  SCOPED_TRACE(name);
  const SkinModel m = make_model(a, probe, s);
  const auto tt0 = std::chrono::steady_clock::now();
  const SkinTopology t = compute_topology(m);
  const double ours = std::chrono::duration<double>(std::chrono::steady_clock::now() - tt0).count();
  check_shells(m, t, name);
  const CgalMesh cm = cgal_mesh(a, probe, s);
  std::cout << name << " probe " << probe << " s " << s << ": ours " << betti(t) << " (" << ours
            << " s); CGAL mesh " << cm.vertices << " vertices, " << cm.faces << " faces, " << cm.components
            << " components, total Euler " << cm.total_euler << " (" << cm.seconds << " s)\n";
  ASSERT_TRUE(cm.closed) << "CGAL mesh not closed";
  EXPECT_EQ(static_cast<std::size_t>(cm.components), t.shells.size());
  EXPECT_EQ(cm.total_euler, 2L * (t.b0 - t.b1 + t.b2));
  // every component is a closed orientable surface: Euler characteristic even, <= 2
  for (int c = 0; c < cm.components; ++c) {
    EXPECT_EQ(cm.euler[c] % 2, 0);
    EXPECT_LE(cm.euler[c], 2);
  }
  // orientation: the component with the highest vertex bounds a body from outside
  int top = -1;
  double zmax = -1e300;
  for (std::size_t i = 0; i < cm.tris.size(); ++i) {
    if (cm.tris[i].vertex(0).z() > zmax) {
      zmax = cm.tris[i].vertex(0).z();
      top = cm.tri_component[i];
    }
  }
  ASSERT_GE(top, 0);
  const double outer_sign = cm.volume[top] > 0 ? 1.0 : -1.0;
  int cgal_outer = 0, cgal_cavity = 0;
  for (int c = 0; c < cm.components; ++c) (cm.volume[c] * outer_sign > 0 ? cgal_outer : cgal_cavity)++;
  EXPECT_EQ(cgal_outer, t.b0) << "CGAL components bounding bodies from outside";
  EXPECT_EQ(cgal_cavity, t.b2) << "CGAL components bounding cavities";
  // seeds -> CGAL components
  using TriIt = std::vector<K::Triangle_3>::const_iterator;
  using Prim = CGAL::AABB_triangle_primitive<K, TriIt>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Prim>>;
  Tree tree(cm.tris.begin(), cm.tris.end());
  tree.accelerate_distance_queries();
  std::map<int, int> shell_of_component;
  double max_dist = 0;
  for (std::size_t i = 0; i < t.shells.size(); ++i) {
    const Vec3& q = t.shells[i].seed;
    const auto pp = tree.closest_point_and_primitive(K::Point_3(q.x(), q.y(), q.z()));
    const double d = std::sqrt(CGAL::to_double(CGAL::squared_distance(pp.first, K::Point_3(q.x(), q.y(), q.z()))));
    max_dist = std::max(max_dist, d);
    const int c = cm.tri_component[pp.second - cm.tris.begin()];
    EXPECT_LT(d, 0.5) << "shell " << i << " seed far from CGAL's mesh";
    const auto ins = shell_of_component.emplace(c, static_cast<int>(i));
    EXPECT_TRUE(ins.second) << "shells " << ins.first->second << " and " << i << " both on CGAL component " << c;
    const bool cgal_cavity_comp = cm.volume[c] * outer_sign < 0;
    EXPECT_EQ(t.shells[i].cavity, cgal_cavity_comp) << "shell " << i << " cavity flag vs CGAL orientation";
  }
  std::cout << "  seeds: max distance to CGAL mesh " << max_dist << " A, " << shell_of_component.size()
            << " distinct CGAL components\n";
}

// Configurations with known topology.
Atoms ring(int n, double radius, double r, double jitter, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  Atoms a;
  for (int i = 0; i < n; ++i) {
    const double phi = 2 * M_PI * i / n;
    a.centers.emplace_back(radius * std::cos(phi) + u(rng), radius * std::sin(phi) + u(rng), u(rng));
    a.radii.push_back(r + u(rng) * 0.2);
  }
  return a;
}

Atoms hollow_shell(int n, double radius, double r) {
  Atoms a;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double rr = std::sqrt(1.0 - z * z);
    a.centers.emplace_back(radius * rr * std::cos(golden * i), radius * rr * std::sin(golden * i), radius * z);
    a.radii.push_back(r);
  }
  return a;
}

const double kShrinks[] = {0.3, 0.5, 0.7};

}  // namespace

// =============================================================================================

TEST(Topology, OneAtom) {
  for (double s : kShrinks) {
    Atoms a;
    a.centers = {Vec3(1.0, 2.0, -3.0)};
    a.radii = {1.6};
    const SkinModel m = make_model(a, 1.4, s);
    const SkinTopology t = compute_topology(m);
    check_shells(m, t, "one atom");
    EXPECT_EQ(t.b0, 1);
    EXPECT_EQ(t.b1, 0);
    EXPECT_EQ(t.b2, 0);
    EXPECT_EQ(t.euler_characteristic, 1);
    ASSERT_EQ(t.shells.size(), 1u);
    EXPECT_FALSE(t.shells[0].cavity);
    EXPECT_EQ(t.shells[0].complement_component, 0);
    EXPECT_EQ(t.complex_counts, (std::array<std::size_t, 4>{1, 0, 0, 0}));
    const double rs = std::sqrt(s) * kSqrt2 * 3.0;
    EXPECT_NEAR((t.shells[0].seed - a.centers[0]).norm(), rs, 1e-9 * rs);
  }
}

TEST(Topology, TwoDistantAtomsAndTwoOverlappingAtoms) {
  for (double s : kShrinks) {
    Atoms a;
    a.centers = {Vec3(0, 0, 0), Vec3(20, 0, 0)};
    a.radii = {1.5, 1.8};
    const SkinModel m = make_model(a, 1.4, s);
    const SkinTopology t = compute_topology(m);
    check_shells(m, t, "two distant atoms");
    EXPECT_EQ(t.b0, 2);
    EXPECT_EQ(t.b1, 0);
    EXPECT_EQ(t.b2, 0);
    ASSERT_EQ(t.shells.size(), 2u);
    EXPECT_NE(t.shells[0].body_component, t.shells[1].body_component);
    EXPECT_EQ(t.complex_counts, (std::array<std::size_t, 4>{2, 0, 0, 0}));
    // one seed on each atom's sphere
    std::set<int> near;
    for (const Shell& sh : t.shells) {
      for (int i = 0; i < 2; ++i) {
        const double rs = std::sqrt(s) * kSqrt2 * (a.radii[i] + 1.4);
        if (std::abs((sh.seed - a.centers[i]).norm() - rs) < 1e-9 * rs) near.insert(i);
      }
      EXPECT_FALSE(sh.cavity);
      EXPECT_EQ(sh.complement_component, 0);
    }
    EXPECT_EQ(near.size(), 2u);

    a.centers[1] = Vec3(4.0, 0, 0);
    const SkinModel m2 = make_model(a, 1.4, s);
    const SkinTopology t2 = compute_topology(m2);
    check_shells(m2, t2, "two overlapping atoms");
    EXPECT_EQ(t2.b0, 1);
    EXPECT_EQ(t2.b1, 0);
    EXPECT_EQ(t2.b2, 0);
    EXPECT_EQ(t2.shells.size(), 1u);
    EXPECT_EQ(t2.complex_counts, (std::array<std::size_t, 4>{2, 1, 0, 0}));
  }
}

TEST(Topology, RingHasOneTunnel) {
  // 12 atoms on a circle of radius 5: neighbours 2.59 apart, skin radius sqrt(2) 1.2 = 1.70: every
  // neighbour pair overlaps (1.70 > 1.29) and no triangle is filled (circumradius 5 > 1.70).
  struct Case {
    const char* name;
    Atoms atoms;
  };
  std::vector<Case> cases;
  cases.push_back({"planar ring", ring(12, 5.0, 1.2, 0.0, 1)});
  cases.push_back({"jittered ring", ring(12, 5.0, 1.2, 0.12, 2)});
  for (const Case& c : cases) {
    for (double s : kShrinks) {
      const SkinModel m = make_model(c.atoms, 0.0, s);
      const SkinTopology t = compute_topology(m);
      check_shells(m, t, c.name);
      std::cout << c.name << " s " << s << ": " << betti(t) << "\n";
      EXPECT_EQ(t.b0, 1) << c.name;
      EXPECT_EQ(t.b1, 1) << c.name;
      EXPECT_EQ(t.b2, 0) << c.name;
      EXPECT_EQ(t.euler_characteristic, 0);
      ASSERT_EQ(t.shells.size(), 1u);
      EXPECT_FALSE(t.shells[0].cavity);
      EXPECT_EQ(t.complex_counts[0], 12u);
      EXPECT_EQ(t.complex_counts[1], 12u);
      EXPECT_EQ(t.complex_counts[2], 0u);
      EXPECT_EQ(t.complex_counts[3], 0u);
      // sanity of the configuration: the centre is outside, the ring circle inside
      EXPECT_GT(m.value(Vec3(0, 0, 0)), 0.0);
      for (int i = 0; i < 120; ++i) {
        const double phi = 2 * M_PI * i / 120;
        EXPECT_LT(m.value(Vec3(5 * std::cos(phi), 5 * std::sin(phi), 0)), 0.0);
      }
    }
  }
}

TEST(Topology, HollowShellHasOneCavity) {
  // 200 atoms on a sphere of radius 8 (Fibonacci points, ~2.2 A apart), skin radius 2.12:
  // surface triangles filled (circumradius ~1.3), the inside empty (circumradius ~8).
  const Atoms a = hollow_shell(200, 8.0, 1.5);
  for (double s : kShrinks) {
    const SkinModel m = make_model(a, 0.0, s);
    const SkinTopology t = compute_topology(m);
    check_shells(m, t, "hollow shell");
    std::cout << "hollow shell s " << s << ": " << betti(t) << "\n";
    EXPECT_EQ(t.b0, 1);
    EXPECT_EQ(t.b1, 0);
    EXPECT_EQ(t.b2, 1);
    EXPECT_EQ(t.euler_characteristic, 2);
    ASSERT_EQ(t.shells.size(), 2u);
    int cav = t.shells[0].cavity ? 0 : 1;
    EXPECT_TRUE(t.shells[cav].cavity);
    EXPECT_FALSE(t.shells[1 - cav].cavity);
    EXPECT_EQ(t.shells[1 - cav].complement_component, 0);
    EXPECT_GT(t.shells[cav].complement_component, 0);
    EXPECT_LT(t.shells[cav].seed.norm(), 8.0) << "cavity seed must be inside the shell of atoms";
    EXPECT_GT(t.shells[1 - cav].seed.norm(), 8.0) << "outer seed must be outside the shell of atoms";
    // sanity of the configuration: the centre is outside the body, the sphere of radius 8 inside
    EXPECT_GT(m.value(Vec3(0, 0, 0)), 0.0);
    std::mt19937_64 rng(3);
    std::normal_distribution<double> g;
    for (int i = 0; i < 500; ++i) {
      const Vec3 u = Vec3(g(rng), g(rng), g(rng)).normalized();
      EXPECT_LT(m.value(8.0 * u), 0.0);
    }
  }
}

TEST(Topology, SharedMolecules) {
  const char* names[] = {"born-ion.pqr", "gly.pqr", "membrane-helix.pqr", "pept.pdb",
                         "1hpv.pdb", "2lzt.pqr", "1a63.pqr"};
  for (const char* name : names) {
    const Atoms a = read_molecule(name);
    for (double probe : {1.4, 0.0}) {
      const SkinModel m = make_model(a, probe, 0.5);
      const auto t0 = std::chrono::steady_clock::now();
      const SkinTopology t = compute_topology(m);
      const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      check_shells(m, t, std::string(name) + " probe " + std::to_string(probe));
      std::cout << name << " (" << a.centers.size() << " atoms) probe " << probe << ": " << betti(t) << " ("
                << sec << " s)\n";
      ::testing::Test::RecordProperty(std::string(name) + (probe > 0 ? "_probe1.4" : "_probe0"), betti(t));
    }
  }
}

TEST(Topology, LysozymeShellCounts) {
  const Atoms a = read_molecule("2lzt.pqr");
  {
    const SkinModel m = make_model(a, 0.0, 0.5);
    const SkinTopology t = compute_topology(m);
    check_shells(m, t, "2lzt probe 0");
    EXPECT_EQ(t.shells.size(), 64u);
    EXPECT_EQ(t.b0, 1);
    EXPECT_EQ(t.b2, 63);
  }
  {
    const SkinModel m = make_model(a, 1.4, 0.5);
    const SkinTopology t = compute_topology(m);
    check_shells(m, t, "2lzt probe 1.4");
    EXPECT_EQ(t.b0, 1);
    EXPECT_EQ(t.b1, 0);
    EXPECT_EQ(t.b2, 0);
    EXPECT_EQ(t.shells.size(), 1u);
  }
}

TEST(TopologyVsCgal, ConstructedConfigurations) {
  compare_with_cgal(ring(12, 5.0, 1.2, 0.12, 2), 0.0, 0.5, "jittered ring");
  compare_with_cgal(ring(12, 5.0, 1.2, 0.12, 2), 0.0, 0.3, "jittered ring");
  compare_with_cgal(hollow_shell(200, 8.0, 1.5), 0.0, 0.5, "hollow shell");
  compare_with_cgal(hollow_shell(200, 8.0, 1.5), 0.0, 0.7, "hollow shell");
}

TEST(TopologyVsCgal, SmallMolecules) {
  for (const char* name : {"gly.pqr", "pept.pdb", "membrane-helix.pqr"}) {
    const Atoms a = read_molecule(name);
    compare_with_cgal(a, 0.0, 0.5, name);
    compare_with_cgal(a, 1.4, 0.5, name);
  }
  compare_with_cgal(read_molecule("membrane-helix.pqr"), 0.0, 0.3, "membrane-helix.pqr");
}

TEST(TopologyVsCgal, Lysozyme) {
  const Atoms a = read_molecule("2lzt.pqr");
  compare_with_cgal(a, 0.0, 0.5, "2lzt.pqr");
  compare_with_cgal(a, 1.4, 0.5, "2lzt.pqr");
}

TEST(TopologyVsCgal, Protein1a63) {
  compare_with_cgal(read_molecule("1a63.pqr"), 1.4, 0.5, "1a63.pqr");
}
