// Helpers of the RUB mesher tests: test inputs (molecules, rings, hollow spheres), an
// independent analysis of a triangle mesh, the property checks of one mesh (gtest failures
// naming the property and the first offender), meshing in this process or in a forked child
// with a deadline, and CGAL's skin mesher on the same balls as an oracle.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/topology.hpp"

namespace skinmesh::test {

using surface::RubParameters;
using surface::RubResult;
using surface::SkinModel;
using surface::SkinParameters;
using surface::SkinTopology;
using surface::SurfaceMesh;
using surface::Vec3;
using Triangle = std::array<int, 3>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;

// ---------------------------------------------------------------------------------------------
// Inputs.

struct Atoms {
  std::vector<Vec3> centers;
  std::vector<double> radii;
  void add(const Vec3& c, double r) {
    centers.push_back(c);
    radii.push_back(r);
  }
};

// A molecule of the shared data (../shared/data/molecules/), by file name.
Atoms load_molecule(const std::string& file);

// n atoms evenly on a circle of radius big_r in the z = 0 plane. With probe 0 and
// 2 big_r sin(pi/n) < 2 sqrt(2) r the neighbours' skin balls overlap (a closed chain), and with
// the circumradius of three consecutive centres (about big_r) above sqrt(2) r no triangle of
// the alpha complex is filled: the body is a solid torus, genus 1.
Atoms ring_of_atoms(int n, double big_r, double r);

// n atoms spread over a sphere of radius big_r on a golden-angle spiral. Dense enough that the
// alpha complex's triangles close the sphere, and empty inside: the body has one cavity.
Atoms hollow_sphere_of_atoms(int n, double big_r, double r);

// ---------------------------------------------------------------------------------------------
// Mesh analysis: plain index arithmetic, shared by our mesh and CGAL's.

struct Component {
  int faces = 0, edges = 0, vertices = 0;
  double area = 0.0, signed_volume = 0.0;
  int euler() const { return vertices - edges + faces; }
};

struct Analysis {
  std::size_t degenerate_triangles = 0;  // repeated vertex index or out-of-range index
  std::size_t open_or_nonmanifold_edges = 0;  // edges without exactly two triangles
  std::size_t misoriented_edges = 0;  // two triangles traversing the edge the same way
  std::size_t nonmanifold_vertices = 0;  // vertices whose triangles form more than one fan
  std::size_t unused_vertices = 0;
  std::vector<int> component_of_triangle;
  std::vector<Component> components;
  double min_angle_deg = 180.0;
  double fraction_below_20 = 0.0;  // of all triangle angles
  double area = 0.0, signed_volume = 0.0;
  int euler() const {
    int chi = 0;
    for (const Component& c : components) chi += c.euler();
    return chi;
  }
};

// Combinatorics and figures of a triangle mesh, from the index arithmetic alone.
Analysis analyse(const std::vector<Vec3>& vertices, const std::vector<Triangle>& triangles);

// ---------------------------------------------------------------------------------------------
// The checks on one of our meshes.

struct CheckOptions {
  // Also require the converse: every Delaunay facet of the vertices whose Voronoi edge meets
  // the skin is a mesh triangle (the mesh is the whole restricted Delaunay triangulation).
  // Long Voronoi edges through the body make this costly, so only on small meshes.
  bool full_restricted_delaunay = false;
  bool print = true;
};

struct Summary {
  Analysis analysis;
  std::size_t shells_with_triangles = 0;
  double check_seconds = 0.0;
};

// Runs every property check on one mesh; failures name the property and the first offender.
Summary check_mesh(const SkinModel& skin, const SkinTopology& topo, const SurfaceMesh& mesh,
                   const RubParameters& params, const std::string& name, const CheckOptions& opt = {});

// ---------------------------------------------------------------------------------------------
// Meshing in this process.

struct Meshed {
  SkinModel skin;
  SkinTopology topo;
  RubResult result;
  double seconds_model = 0, seconds_topology = 0, seconds_mesh = 0;
};

Meshed mesh_atoms(const Atoms& atoms, const SkinParameters& sp, const RubParameters& rp = {});

// The mesher warns about shells it could not seed or close; a good input gives none.
void expect_no_warnings(const Meshed& m, const std::string& name);

// The two results are bit for bit the same mesh (and retained triangulation).
void expect_same_mesh(const RubResult& a, const RubResult& b, const std::string& what);

// One row of figures on stdout, for the reports.
void print_row(const std::string& name, std::size_t atoms, const Meshed& m, const Summary& s);

// ---------------------------------------------------------------------------------------------
// Meshing in a child process, for inputs that might make the mesher loop: a hang becomes a
// failure with a deadline instead of a stuck suite.

struct Isolated {
  enum class Outcome { meshed, threw, timed_out, crashed } outcome = Outcome::crashed;
  std::string message;
  double seconds = 0.0;
  SurfaceMesh mesh;  // without shells: the parent recomputes the topology
  std::string warnings;  // RubResult::warnings, one a line
};

// Meshes in a child process (volume's run_isolated); one still running after timeout_seconds
// (rounded up to whole seconds) is ended.
Isolated mesh_isolated(const Atoms& atoms, const SkinParameters& sp, const RubParameters& rp, double timeout_seconds);

// ---------------------------------------------------------------------------------------------
// CGAL's skin mesher on exactly our balls.

struct CgalMesh {
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;
  double seconds = 0.0;
};

// pad: CGAL bounds its triangulation by an octahedron close to the balls, which bulges the skin
// of a lone ball by up to 1.6 % (../shared/docs/backend-pitfalls.md). Tiny balls far away push
// the octahedron out; their own little components are dropped from the result.
CgalMesh cgal_skin_mesh(const SkinModel& skin, int subdivisions, bool pad);

// ---------------------------------------------------------------------------------------------

constexpr double kProbe = 1.4;
constexpr double kShrink = 0.5;

inline SkinParameters default_skin() { return SkinParameters{kProbe, kShrink}; }

// The numbers in ascending order, separated by spaces (for messages).
std::string sorted_list(std::vector<int> v);

}  // namespace skinmesh::test
