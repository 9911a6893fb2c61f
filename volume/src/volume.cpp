#include "skinmesh/volume/volume.hpp"

namespace skinmesh::volume {
const char* stage_status() { return "not implemented"; }
}  // namespace skinmesh::volume
