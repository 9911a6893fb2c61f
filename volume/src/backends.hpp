// The backends' common interface: each meshes a Domain and returns tets over the domain's
// points (kept first, in order) plus the points it added; the stage then orients, labels,
// checks and measures the result the same way for all of them. Which backends there are is
// the table in backend_table.cpp.
#pragma once

#include <array>
#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include "domain.hpp"
#include "skinmesh/surface/rub_mesher.hpp"

namespace skinmesh::volume::detail {

struct RawMesh {
  std::vector<Vec3> points;              // the domain's points first, unchanged, then new ones
  std::vector<std::array<int, 4>> tets;  // any orientation
  std::vector<int> region;               // backend's region id per tet; empty when it has none
  std::string settings;                  // what was asked of the backend, for the report
  std::vector<std::string> warnings;
  std::vector<std::pair<std::string, double>> phases;  // wall time of each step, seconds
};

// Wall-clock seconds since start, for the phase timings.
double seconds_since(std::chrono::steady_clock::time_point start);

// A number as a backend setting is written: "1.5", "15", "0.001".
std::string format_number(double value);

// A backend: meshes the domain; `rub` is the surface mesher's result (the surface mesh and
// its retained triangulation), for backends that start from that triangulation. Throws
// VolumeError when the backend refuses the domain or fails.
using BackendRunner = RawMesh (*)(const Domain& domain, const surface::RubResult& rub,
                                  const VolumeParameters& params);

RawMesh run_tetgen(const Domain& domain, const surface::RubResult& rub, const VolumeParameters& params);
RawMesh run_cgal(const Domain& domain, const surface::RubResult& rub, const VolumeParameters& params);
RawMesh run_gmsh(const Domain& domain, const surface::RubResult& rub, const VolumeParameters& params);
// Our own refinement, seeded by the mesher's retained triangulation (rub_backend.cpp).
RawMesh run_rub(const Domain& domain, const surface::RubResult& rub, const VolumeParameters& params);

// The backend's row of the table with its runner, run in a forked child process (so that a
// crash of the library costs this run only); the mesh comes back through a pipe. A crash or
// an exception in the child becomes a VolumeError naming the backend.
RawMesh run_backend(Backend backend, const Domain& domain, const surface::RubResult& rub,
                    const VolumeParameters& params);

// Lines of a library's log quoted in an error message, each prefixed "\n  <prefix>: ".
std::string log_excerpt(const std::string& log, const std::string& prefix, std::size_t max_lines = 12);

// Pairs of domain triangles that intersect other than in a shared vertex or edge (each pair
// once, as domain triangle indices), at most max_pairs of them.
std::vector<std::array<int, 2>> find_self_intersections(const Domain& domain,
                                                        std::size_t max_pairs = 20);

}  // namespace skinmesh::volume::detail
