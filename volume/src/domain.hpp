// The meshing domain both backends receive: the kept surface triangles and an outer boundary
// as one piecewise-linear complex, a seed point per region, and the target edge lengths.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include "skinmesh/surface/rub_mesher.hpp"
#include "sizing.hpp"
#include "skinmesh/volume/volume.hpp"

namespace skinmesh::volume::detail {

struct RegionSeed {
  Vec3 point;
  int region = 0;
};

struct Domain {
  // Kept surface vertices first (surface_points of them, in surface-mesh order; surface_vertex
  // maps them back), then the outer boundary's vertices.
  std::vector<Vec3> points;
  std::size_t surface_points = 0;
  std::vector<int> surface_vertex;
  // Kept surface triangles (as oriented in the surface mesh), then the outer boundary
  // (oriented out of the domain) from index outer_first on.
  std::vector<std::array<int, 3>> triangles;
  std::size_t outer_first = 0;
  std::vector<int> marker;        // kBoundary* of each triangle
  std::vector<int> back_region;   // region behind each triangle (against its normal)
  std::vector<int> front_region;  // region in front of it; 0 outside the domain
  std::vector<int> surface_triangle;  // surface-mesh index of each kept triangle; -1 outer
  // The open parts the triangles cut the domain into: each body component (with the cavities
  // it fills), each kept cavity, the bulk solvent. Part behind and in front of each triangle
  // (-1: outside the domain), the region of each part, and the kept shell of each triangle
  // (-1: outer boundary). Backends that mesh volume by volume (gmsh) read them.
  std::vector<int> back_part, front_part;
  std::vector<int> part_region;
  std::vector<int> triangle_shell;
  std::vector<RegionSeed> seeds;
  std::vector<double> point_size;  // target edge length at each point, A
  std::shared_ptr<const SizingField> sizing;  // target edge length anywhere
  double grading = 0.0;
  double max_edge = 0.0;           // edge length of a regular tet of max_volume; 0 = none
  DomainInfo info;
};

Domain build_domain(const surface::SurfaceMesh& surface, const VolumeParameters& params);

// A closed triangulated outer boundary, triangles oriented outwards.
struct OuterBoundary {
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> triangles;
};

// Geodesic sphere (subdivided icosahedron) with edges of about `edge` or shorter.
OuterBoundary sphere_boundary(const Vec3& centre, double radius, double edge);
// Box faces as grids of squares of about `edge` or smaller, each split into two triangles.
OuterBoundary box_boundary(const Vec3& lo, const Vec3& hi, double edge);

// A point strictly inside each region of the domain (one per body component, one per kept
// cavity, one for the solvent). Throws VolumeError when a region has no safe seed.
std::vector<RegionSeed> region_seeds(const Domain& domain, const surface::SurfaceMesh& surface);

// Regions on both sides of a surface-mesh triangle and its boundary id under a cavity mode.
struct SurfaceSides {
  bool kept = true;
  int marker = kBoundaryMolecularSurface;
  int back = kRegionMolecule;
  int front = kRegionSolvent;
};
SurfaceSides surface_sides(const surface::Shell& shell, CavityMode cavities);

// Radius of the sphere about the outer sphere's centre inscribed in its polyhedron (shrunk by a
// rounding margin); unused for a box.
double outer_inradius(const Domain& domain);
// Strictly inside the outer boundary polyhedron, tested conservatively: inside the inscribed
// sphere (outer_inradius), or inside the box by a rounding margin.
bool strictly_inside_outer(const Domain& domain, double inradius, const Vec3& x);

// Target edge length of a regular tet of the given volume.
double regular_tet_edge(double volume);

}  // namespace skinmesh::volume::detail
