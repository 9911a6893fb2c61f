// The ranges of the RUB mesher's parameters that validate() (rub_mesher.hpp) accepts, in one
// place: the command line's option checks and --help state the same numbers.
#pragma once

#include <cstdio>
#include <string>

namespace skinmesh::surface {

// 0 < epsilon < kMaxEpsilon: the bound of the homeomorphism theorem.
constexpr double kMaxEpsilon = 0.279;
// kMinPlacementFactor < placement_factor <= kMaxPlacementFactor.
constexpr double kMinPlacementFactor = 1.0;
constexpr double kMaxPlacementFactor = 3.0;
// kMinScaffoldClearance <= scaffold_clearance <= kMaxScaffoldClearance, in local length scales.
constexpr double kMinScaffoldClearance = 0.6;
constexpr double kMaxScaffoldClearance = 10.0;

// A bound as the messages write it: "0.279", "3", "0.6".
inline std::string bound_text(double bound) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", bound);
  return text;
}

}  // namespace skinmesh::surface
