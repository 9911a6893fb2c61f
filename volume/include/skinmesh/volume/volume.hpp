// The volume stage: tetrahedral meshes of the molecule, the solvent around it up to an outer
// boundary, and its buried cavities, for Poisson-Boltzmann finite-element solvers.
//
// The RUB surface mesh is kept exactly: every molecular-surface triangle is a face of the
// tetrahedral mesh with a molecule tet behind it and a solvent (or cavity) tet in front of it,
// and no point is added on the surface unless VolumeParameters::allow_surface_steiner is set.
// The backends (backends(): one table, see backend_table.cpp) mesh the same domain with the
// same quality targets: rub, the default (Delaunay refinement of the surface mesher's retained
// triangulation, then sliver removal; rub_backend.cpp), TetGen (constrained Delaunay refinement
// of the surface plus the outer boundary), CGAL Mesh_3 (Delaunay refinement with the surface
// protected; see cgal_backend.cpp for how) and gmsh's HXT (Delaunay refinement and gmsh's
// optimizer inside the kept surface). The three libraries run in a forked child process, so
// that their crash is an error.
//
// Markers and orientations follow ../shared/docs/mesh-conventions.md.
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "skinmesh/surface/rub_mesher.hpp"

namespace skinmesh::volume {

using surface::Vec3;

// Region ids of tetrahedra and boundary ids of triangles (mesh-conventions.md).
constexpr int kRegionMolecule = 1;
constexpr int kRegionSolvent = 2;
constexpr int kRegionCavity = 3;
constexpr int kBoundaryMolecularSurface = 1;
constexpr int kBoundaryOuter = 2;
constexpr int kBoundaryCavitySurface = 3;

enum class Backend { tetgen, cgal, gmsh, rub };
// What buried cavities become: solvent (region 2, their surface marked 1), part of the
// molecule (filled: the cavity surface is dropped from the domain), or their own region 3
// (surface marked 3).
enum class CavityMode { solvent, molecule, separate };
enum class OuterShape { sphere, box };

const char* to_string(Backend backend);
const char* to_string(CavityMode mode);
const char* to_string(OuterShape shape);

// One row of the backend table, in the order `compare` runs them.
struct BackendInfo {
  Backend id;
  const char* name;          // as on the command line (--backend NAME)
  // Meshes from the surface mesher's retained triangulation (RubResult::delaunay), so the
  // RubResult handed to mesh_volume must carry it.
  bool needs_triangulation;
  // Runs in a forked child, so that a library that crashes on bad input costs that run only;
  // our own rub backend fails by exception and runs in the calling process.
  bool isolated;
  const char* description;   // one line, for --help and reports
};
// Every backend once.
const std::vector<BackendInfo>& backends();
const BackendInfo& backend_info(Backend backend);
// The backend of that name; throws std::invalid_argument listing the valid names.
Backend backend_from_string(const std::string& name);
// "tetgen, cgal, gmsh": the names in table order.
std::string backend_names(const std::string& separator = ", ");

// Every knob of the stage, with its default; the `volume` and `compare` commands mirror them.
struct VolumeParameters {
  Backend backend = Backend::rub;
  CavityMode cavities = CavityMode::separate;
  OuterShape outer_shape = OuterShape::sphere;

  // Distance (A) kept between the molecular surface and the outer boundary. 0 = the default
  // rule: the boundary at least 3 molecule radii from the centre and at least 20 A from every
  // surface point (molecule radius: largest distance of a surface vertex from the centre of
  // the surface's bounding box; for a box, per axis, the half-width plus the margin).
  double margin = 0.0;

  // Quality targets, the same for every backend (gmsh refines to the sizing only; its report
  // checks the targets all the same).
  double radius_edge = 2.0;    // largest circumradius / shortest edge of a tet (>= 1)
  double min_dihedral = 18.0;  // smallest dihedral angle, degrees (0 = no target)
  double max_dihedral = 150.0; // largest dihedral angle, degrees (0 = no target)
  double max_volume = 0.0;     // largest tet volume, A^3 (0 = no bound)
  // Target edge length h(x) = h_surface + grading * distance(x, molecular surface), capped by
  // max_volume: tets next to the molecule have the surface mesh's size and grow linearly
  // away from it. 0 = uniform (the whole solvent at the surface size: very many tets).
  double grading = 0.3;

  // Let the backend split molecular-surface triangles (Steiner points on the surface) to
  // reach the quality targets; the surface is then no longer the RUB mesh itself.
  bool allow_surface_steiner = false;

  // TetGen: its mesh optimizer (flips and smoothing, -o/) works on every tet with a dihedral
  // angle above this, degrees (TetGen's own default is 165). Slivers have one near 180, so a
  // tighter bound removes most small dihedral angles (2lzt: 28 tets below 15 deg instead of
  // 2,055) at the price of some radius-edge ratios above the target (162 tets, worst 2.2).
  // 0 = TetGen's default.
  double tetgen_max_dihedral = 150.0;

  // TetGen: extra switches appended to the ones the stage builds (e.g. "O7" or "V").
  std::string tetgen_switches;

  // CGAL Mesh_3 optimizers, run in this order after refinement: ODT, Lloyd, perturb, exude.
  bool cgal_odt = false;
  bool cgal_lloyd = false;
  bool cgal_perturb = true;
  bool cgal_exude = true;
  double cgal_optimizer_seconds = 60.0;  // time limit of each optimizer (0 = none)

  // gmsh (HXT, Mesh.Algorithm3D 10): its optimizer (Mesh.Optimize) reworks the tets whose
  // quality (gmsh's gamma, inradius over circumradius scaled to 1 for the regular tet) is
  // below this (Mesh.OptimizeThreshold, gmsh's default 0.3). Higher removes more small
  // dihedral angles and takes much longer (2lzt: 0.5 takes about 14 times as long). 0 = no
  // optimizer.
  double gmsh_optimize_threshold = 0.3;
  // gmsh: threads HXT and the optimizer use (General.NumThreads).
  int gmsh_threads = 1;

  // Print the backend's own log (TetGen's, gmsh's) on stderr after it ran; by default it is
  // kept only to quote in error messages.
  bool backend_log = false;

  // rub: passes of the improvement over the tets that miss a target (each pass tries edge
  // removal, 2-3 flips, smoothing and vertex insertion on every such tet, worst first; it stops
  // early when a pass changes nothing).
  std::size_t rub_improvement_passes = 12;

  // Geometric order of the output: 1 linear tets; 2 ten-node tets whose mid-edge nodes on the
  // molecular and cavity surface lie on the skin and those on the outer sphere on the sphere
  // (curve_mesh, curve_mesh.cpp). The straight mesh is made, checked and measured as for 1;
  // order 2 needs the skin model (mesh_volume's `skin`).
  int order = 1;
};

// Throws std::invalid_argument naming the field when a value is out of range.
void validate(const VolumeParameters& params);

// A tetrahedral mesh with its regions and its boundary and interface triangles.
struct VolumeMesh {
  // The first surface_points points are surface-mesh vertices, at their coordinates, in the
  // surface mesh's order: surface_vertex[i] is the surface-mesh index of point i. All of them
  // for the default cavity mode; the vertices of filled cavities (CavityMode::molecule) are
  // left out. Points added by the backend follow.
  std::vector<Vec3> points;
  std::size_t surface_points = 0;
  std::vector<int> surface_vertex;
  std::vector<std::array<int, 4>> tets;  // positively oriented: det[p1-p0, p2-p0, p3-p0] > 0
  std::vector<int> tet_region;           // kRegion* per tet
  // Interface and outer-boundary triangles, each once: molecular surface and cavity surface
  // oriented out of the molecule, the outer boundary out of the domain.
  std::vector<std::array<int, 3>> boundary_triangles;
  std::vector<int> boundary_marker;  // kBoundary* per triangle
};

// Per-tet shape figures, parallel to VolumeMesh::tets.
struct TetQuality {
  std::vector<double> min_dihedral;  // degrees
  std::vector<double> max_dihedral;  // degrees
  std::vector<double> radius_edge;   // circumradius / shortest edge (0.612 for a regular tet)
  std::vector<double> radius_ratio;  // 3 inradius / circumradius (1 regular, 0 flat)
  std::vector<double> volume;        // A^3
};

struct Histogram {
  double lo = 0.0, hi = 0.0;        // range covered by the bins
  std::vector<std::size_t> counts;  // equal-width bins
};

struct Statistic {
  double min = 0.0, max = 0.0, mean = 0.0;
};

struct QualityReport {
  std::size_t tets = 0;
  std::size_t vertices = 0;
  Statistic min_dihedral;  // of each tet's smallest dihedral angle
  Statistic max_dihedral;  // of each tet's largest dihedral angle
  Statistic radius_edge;
  Statistic radius_ratio;
  Statistic volume;
  // Tets with a dihedral angle below 5, 10, 15 degrees and above 165 degrees.
  std::size_t dihedral_below_5 = 0, dihedral_below_10 = 0, dihedral_below_15 = 0;
  std::size_t dihedral_above_165 = 0;
  std::size_t nonpositive_volumes = 0;  // tets with det <= 0 (0 for a valid mesh)
  Histogram dihedral_histogram;         // all six angles of every tet, 0..180 degrees, 1-degree bins
  Histogram radius_edge_histogram;      // 0.5..3.5, bins of 0.05 (larger values in the last bin)
  std::array<double, 4> region_volume{};     // index = region id (1..3); [0] unused
  std::array<std::size_t, 4> region_tets{};  // index = region id
  double total_volume = 0.0;   // sum of all tet volumes
  double domain_volume = 0.0;  // volume enclosed by the outer boundary polyhedron
};

// Whether the molecular surface is in the mesh exactly, as the volume stage promises.
struct ConformityReport {
  bool surface_exact = false;  // all of the below hold (and no Steiner point on the surface)
  std::size_t surface_triangles = 0;   // surface-mesh triangles the domain keeps
  std::size_t triangles_present = 0;   // of them, faces of two tets with the right regions
  std::size_t triangles_missing = 0;   // not a face of the mesh
  std::size_t triangles_wrong_sides = 0;  // a face, but not molecule behind / solvent or cavity in front
  std::size_t extra_interface_faces = 0;  // region interfaces that are no surface triangle
  std::size_t surface_points_moved = 0;   // surface vertices not kept at their place
  std::size_t surface_steiner_points = 0; // new points on the molecular interfaces
  std::vector<std::string> problems;      // readable, one per kind of failure
};

// One quality target and what the mesh achieved; a missed target is reported, never hidden.
struct TargetCheck {
  std::string name;      // "radius_edge", "min_dihedral", "max_volume"
  double target = 0.0;
  double achieved = 0.0; // worst value in the mesh
  bool met = false;
  std::size_t violating_tets = 0;
  std::size_t violating_at_surface = 0;  // of them, tets with a vertex on the molecular surface
  // ... and tets whose four vertices all lie on it: no point off the surface can fix those,
  // only splitting surface triangles (allow_surface_steiner) could.
  std::size_t violating_all_surface = 0;
};

// The domain the backends meshed.
struct DomainInfo {
  OuterShape shape = OuterShape::sphere;
  Vec3 centre = Vec3::Zero();
  double radius = 0.0;                       // sphere
  Vec3 box_min = Vec3::Zero(), box_max = Vec3::Zero();  // box
  double molecule_radius = 0.0;              // largest surface-vertex distance from the centre
  double min_clearance = 0.0;                // smallest distance surface vertex - outer boundary
  double volume = 0.0;                       // enclosed by the outer boundary polyhedron
  std::size_t shells_kept = 0;
  std::size_t surface_triangles = 0;         // molecular and cavity surface triangles kept
  std::size_t outer_triangles = 0;
  double surface_edge_mean = 0.0;            // A
  double outer_edge = 0.0;                   // target edge length on the outer boundary, A
};

// The second-order form of a VolumeMesh: one node per edge of the straight mesh, numbered
// after its points (node mesh.points.size() + e is the node of edge e).
struct CurvedMesh {
  std::vector<std::array<int, 2>> edges;  // point indices, smaller first
  std::vector<Vec3> edge_nodes;           // one per edge
  // Ten nodes per tet and six per boundary triangle in VTK's order (tet: vertices 0-3, then the
  // edges 01, 12, 20, 03, 13, 23; triangle: 0-2, then 01, 12, 20), parallel to
  // VolumeMesh::tets and boundary_triangles.
  std::vector<std::array<int, 10>> tets;
  std::vector<std::array<int, 6>> triangles;
};

// What curving did and how close its nodes are to the exact boundary.
struct CurvingReport {
  int order = 1;
  std::size_t edge_nodes = 0;
  std::size_t skin_edges = 0;     // edges of molecular- or cavity-surface triangles
  std::size_t sphere_edges = 0;   // edges of outer-sphere triangles
  std::size_t curved_tets = 0;    // tets with at least one curved edge (before straightening)
  // Tets whose Bezier Jacobian control values were not all positive with the boundary nodes
  // where they belong, and the boundary edges pulled back toward their straight midpoint to
  // make them valid (their nodes are then off the skin or sphere: counted, never hidden).
  std::size_t straightened_tets = 0;
  std::size_t straightened_edges = 0;
  std::size_t unprojected_edges = 0;  // skin edges whose midpoint had no projection (kept straight)
  double max_skin_distance = 0.0;     // largest |f| / |grad f| of a curved skin node, A
  double max_sphere_distance = 0.0;   // largest | |x - c| - R | of a curved sphere node, A
  // Smallest Bezier Jacobian control value over 6 times the straight tet's volume, over all tets
  // (1 for a straight tet; > 0 for every tet of a valid curved mesh).
  double min_scaled_jacobian = 1.0;
  std::size_t invalid_tets = 0;       // tets with a control value <= 0 at the end (0 when valid)
  double seconds = 0.0;
};

struct VolumeResult {
  VolumeMesh mesh;
  CurvedMesh curved;       // empty unless order 2
  CurvingReport curving;
  TetQuality tet_quality;
  QualityReport quality;
  ConformityReport conformity;
  std::vector<TargetCheck> targets;
  DomainInfo domain;
  Backend backend = Backend::rub;
  std::string backend_settings;  // e.g. the TetGen switches used
  std::vector<std::pair<std::string, double>> backend_phases;  // wall time per backend step, s
  std::vector<std::string> warnings;
  double seconds_domain = 0.0, seconds_backend = 0.0, seconds_checks = 0.0;

  bool targets_met() const;
  double seconds() const { return seconds_domain + seconds_backend + seconds_checks + curving.seconds; }
};

// A backend refused the input or failed. offending_triangles are surface-mesh triangle
// indices the backend named (e.g. two intersecting facets), when it named any.
class VolumeError : public std::runtime_error {
 public:
  VolumeError(const std::string& message, std::vector<int> offending_triangles = {})
      : std::runtime_error(message), offending_(std::move(offending_triangles)) {}
  const std::vector<int>& offending_triangles() const { return offending_; }

 private:
  std::vector<int> offending_;
};

// Meshes the domain around `rub.mesh` (a closed, oriented RUB mesh with its shells) with the
// chosen backend, then checks and measures the result. rub.delaunay (the mesher's retained
// triangulation) is used only by backends that need it (BackendInfo::needs_triangulation).
// Throws VolumeError when the backend fails (or crashes: it runs in a child process) and
// std::invalid_argument on bad parameters.
// For params.order 2, skin (the model rub was meshed from) places the surface edges' nodes; it
// may be null for order 1.
VolumeResult mesh_volume(const surface::RubResult& rub, const VolumeParameters& params = {},
                         const surface::SkinModel* skin = nullptr);

// The Bernstein (Bezier) coefficients of the Jacobian determinant of a ten-node tet (VTK node
// order) over the reference tet: the determinant is a cubic, these are its 20 control values,
// and all of them > 0 is sufficient for the Jacobian to be positive everywhere. For a straight
// tet each equals det[p1-p0, p2-p0, p3-p0].
std::array<double, 20> jacobian_bezier_coefficients(const std::array<Vec3, 10>& nodes);

// The second-order form of `mesh`: skin-surface edges' nodes projected onto `skin`, outer-sphere
// edges' onto the sphere of `domain` (a box's edges stay straight), other edges straight; then
// every tet whose Jacobian control values are not all positive has its curved edges pulled back
// toward straight, in steps, until it is valid. `report` gets the counts.
CurvedMesh curve_mesh(const VolumeMesh& mesh, const DomainInfo& domain, const surface::SkinModel& skin,
                      CurvingReport& report);

// The checks mesh_volume runs, usable on any mesh.
TetQuality measure_tets(const VolumeMesh& mesh);
QualityReport summarize_quality(const VolumeMesh& mesh, const TetQuality& quality, double domain_volume);
ConformityReport check_conformity(const VolumeMesh& mesh, const surface::SurfaceMesh& surface,
                                  CavityMode cavities);
std::vector<TargetCheck> check_targets(const VolumeMesh& mesh, const TetQuality& quality,
                                       const VolumeParameters& params);

}  // namespace skinmesh::volume
