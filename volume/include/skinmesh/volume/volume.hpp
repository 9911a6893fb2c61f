// Volume meshing stage: not yet implemented (see the volume issue). The version string lets
// the apps report which stages this build carries.
#pragma once

namespace skinmesh::volume {
const char* stage_status();
}
