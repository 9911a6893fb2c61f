// The project's goals that skinmesh_bench checks, in one table: each table of the benchmark
// checks its goals against these figures, prints them with its results and writes the
// verdicts under these keys into its JSON report. The volume table has checks, no goals.
#pragma once

namespace skinmesh::bench {

// The default table: building the skin model.
struct ModelGoals {
  double speedup = 10.0;  // CGAL::Skin_surface_3 time / ours, on every molecule
  const char* speedup_key = "speedup_10x";
  const char* large_molecule = "achbp";
  double large_seconds = 2.0;  // its model + topology
  const char* large_key = "achbp_under_2s";
};

// --mesh: meshing the surface ("total" = model + topology + mesh).
struct MeshGoals {
  double min_angle = 19.5;  // degrees, on every molecule
  const char* min_angle_key = "min_angle_19_5";
  double floor_ratio = 4.0;  // mesh time / Delaunay floor, on every molecule
  const char* floor_ratio_key = "within_4x_delaunay_floor";
  const char* small_molecule = "1hpv";
  double small_seconds = 3.0;  // its total
  const char* small_key = "1hpv_under_3s";
  double rate_triangles = 200000.0;
  double rate_seconds = 5.0;  // total for that many triangles
  const char* rate_key = "200k_triangles_under_5s";
  const char* large_molecule = "achbp";
  double large_seconds = 30.0;  // its total ...
  double large_mb = 4096.0;     // ... within this peak memory
  const char* large_key = "achbp_under_30s_4GB";
};

inline constexpr ModelGoals kModelGoals{};
inline constexpr MeshGoals kMeshGoals{};

}  // namespace skinmesh::bench
