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

// --scaling: skinmesh surface on large assemblies at 1, 2, ... threads ("total" = the
// program's own total: reading, model, topology, meshing, checks and writing).
struct ScalingGoals {
  const char* timed_molecule = "1f2n_assembly1";
  double timed_seconds = 60.0;  // its total on 2 threads ...
  const char* timed_key = "1f2n_under_60s_on_2_threads";
  double timed_mb = 4096.0;  // ... and its peak memory
  const char* timed_mb_key = "1f2n_under_4GB";
  double bytes_per_sample = 600.0;  // its peak memory per sample
  const char* bytes_key = "1f2n_at_most_600_bytes_a_sample";
  const char* efficiency_molecules[2] = {"actin-dimer", "1f2n_assembly1"};
  double efficiency = 1.7;  // meshing phase, 1 thread / 2 threads
  const char* efficiency_key = "meshing_1_7x_on_2_threads";
  const char* assemblies[2] = {"3j6r_assembly1", "1ihm_assembly1"};
  double assembly_mb = 20480.0;  // meshed completely, every check passing, within this peak
  const char* assemblies_key = "assemblies_within_20GB";
};

inline constexpr ModelGoals kModelGoals{};
inline constexpr ScalingGoals kScalingGoals{};
inline constexpr MeshGoals kMeshGoals{};

}  // namespace skinmesh::bench
