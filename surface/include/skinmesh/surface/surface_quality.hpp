// Quality and topology figures of a triangle surface mesh: per shell the counts, Euler
// characteristic, genus and the closed / manifold / oriented checks, area and enclosed volume;
// over the whole mesh the triangle angles, the min-angle histogram and the edge-length ratio.
// Also an exact self-intersection test (CGAL).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "skinmesh/surface/rub_mesher.hpp"

namespace skinmesh::surface {

// Combinatorial figures of a set of triangles (one shell, or the whole mesh).
struct MeshTopologyFigures {
  std::size_t vertices = 0;   // distinct vertices used by the triangles
  std::size_t edges = 0;      // distinct undirected edges
  std::size_t triangles = 0;
  std::size_t components = 0;  // connected pieces (triangles sharing a vertex are connected)
  int euler_characteristic = 0;  // vertices - edges + triangles
  // Total genus sum over the pieces, (2 components - chi) / 2; set only for closed, edge- and
  // vertex-manifold, consistently oriented triangles (for one piece: (2 - chi) / 2).
  std::optional<int> genus;
  std::size_t boundary_edges = 0;        // in one triangle
  std::size_t non_manifold_edges = 0;    // in three or more triangles
  std::size_t non_manifold_vertices = 0;  // triangles around it do not form one fan or cycle
  std::size_t misoriented_edges = 0;     // in two or more triangles, not as often each way
  bool closed = false;                   // no boundary edge (and at least one triangle)
  bool edge_manifold = false;            // every edge in exactly two triangles (and closed)
  bool vertex_manifold = false;          // no non-manifold vertex
  bool consistently_oriented = false;    // no misoriented edge
};

struct ShellQuality {
  int shell = 0;  // index into SurfaceMesh::shells (or the triangle_shell value)
  MeshTopologyFigures topology;
  double area = 0.0;    // Angstrom^2
  double volume = 0.0;  // signed divergence-theorem volume, Angstrom^3 (< 0 for a cavity shell)
};

// Bins of the per-triangle minimum angle: [0,5), [5,10), ..., [55,60] degrees.
constexpr int kMinAngleBins = 12;
constexpr double kMinAngleBinWidth = 5.0;

struct SurfaceQuality {
  std::vector<ShellQuality> shells;  // one per shell index, also shells without triangles
  MeshTopologyFigures topology;      // all triangles together (shells touching would show here)
  std::size_t vertices = 0;          // SurfaceMesh::vertices.size()
  std::size_t unused_vertices = 0;   // in no triangle
  std::size_t degenerate_triangles = 0;  // zero area (collinear or repeated corners)

  // Angles in degrees over all triangle corners, and the mean of each triangle's smallest.
  double min_angle = 0.0;
  double max_angle = 0.0;
  double mean_min_angle = 0.0;
  std::array<std::size_t, kMinAngleBins> min_angle_histogram{};
  double percent_min_angle_below_20 = 0.0;  // of the triangles
  double percent_min_angle_below_30 = 0.0;
  // Largest longest/shortest edge ratio of a triangle; infinity when an edge has length 0.
  double max_edge_ratio = 0.0;

  double area = 0.0;    // Angstrom^2
  double volume = 0.0;  // sum of the shells' signed volumes: the body minus its cavities
};

// Computes every figure above. Triangles whose shell index (triangle_shell; 0 when it is empty)
// is negative are rejected with std::invalid_argument, as are vertex indices out of range.
SurfaceQuality surface_quality(const SurfaceMesh& mesh);

// Combinatorial figures of the given triangles alone.
MeshTopologyFigures mesh_topology(const std::vector<std::array<int, 3>>& triangles);

// True when two triangles of the mesh intersect other than in a shared vertex or shared edge
// (exact predicates: CGAL Polygon_mesh_processing::does_self_intersect on a Surface_mesh with
// the Epick kernel). A degenerate (zero-area) triangle counts as an intersection. Triangles that
// a Surface_mesh cannot hold as they are (an edge in three or more triangles, a vertex with two
// closed umbrellas, neighbours oriented against each other) go through CGAL's polygon-soup
// orientation first, which reorients them where it can and splits the mesh where it cannot;
// triangles meeting at such a split count as intersecting (they touch). An oriented manifold
// (no edge in three or more triangles, none misoriented, no non-manifold vertex) is tested
// without a Surface_mesh, by spatial blocks in parallel, with the same pairwise decisions.
bool self_intersects(const SurfaceMesh& mesh);
// The same, given the mesh's figures from surface_quality(mesh): their manifold and orientation
// counts spare the test working them out again.
bool self_intersects(const SurfaceMesh& mesh, const SurfaceQuality& quality);

// The same test always through a CGAL Surface_mesh: the reference self_intersects must match.
bool self_intersects_through_surface_mesh(const SurfaceMesh& mesh);

}  // namespace skinmesh::surface
