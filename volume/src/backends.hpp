// The backends' common interface: each meshes a Domain and returns tets over the domain's
// points (kept first, in order) plus the points it added; the stage then orients, labels,
// checks and measures the result the same way for both.
#pragma once

#include <array>
#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include "domain.hpp"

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

// Both throw VolumeError when the backend refuses the domain or fails.
RawMesh run_tetgen(const Domain& domain, const VolumeParameters& params);
RawMesh run_cgal(const Domain& domain, const VolumeParameters& params);
// Our own refinement, seeded by the mesher's retained triangulation (rub_backend.cpp).
RawMesh run_rub(const Domain& domain, const surface::RubResult& rub, const VolumeParameters& params);

// Pairs of domain triangles that intersect other than in a shared vertex or edge (each pair
// once, as domain triangle indices), at most max_pairs of them.
std::vector<std::array<int, 2>> find_self_intersections(const Domain& domain,
                                                        std::size_t max_pairs = 20);

}  // namespace skinmesh::volume::detail
