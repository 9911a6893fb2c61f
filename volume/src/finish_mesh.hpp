// Turns a backend's raw tets into the stage's VolumeMesh: positive orientation, region ids,
// and the boundary and interface triangles with their markers.
#pragma once

#include <string>
#include <vector>

#include "backends.hpp"

namespace skinmesh::volume::detail {

// Regions come from a flood fill that stops at the domain's triangles, each component taking
// the region its bounding triangles put on that side, when every domain triangle is a face;
// the backend's own region ids are checked against it. When triangles were split (Steiner
// points allowed) or are missing, the backend's ids are used. Disagreements and failures go
// to `warnings`; throws VolumeError when no consistent regions can be given.
VolumeMesh finish_mesh(RawMesh raw, const Domain& domain, std::vector<std::string>& warnings);

}  // namespace skinmesh::volume::detail
