// Benchmark helper: the same surface and targets through both backends, one after the other
// (never in parallel, so their times are comparable).
#include <chrono>
#include <exception>

#include "skinmesh/volume/volume.hpp"

namespace skinmesh::volume {

std::vector<BackendRun> compare_backends(const surface::SurfaceMesh& surface,
                                         const VolumeParameters& params) {
  std::vector<BackendRun> runs;
  for (Backend backend : {Backend::tetgen, Backend::cgal}) {
    BackendRun run;
    run.backend = backend;
    VolumeParameters p = params;
    p.backend = backend;
    const auto start = std::chrono::steady_clock::now();
    try {
      run.result = mesh_volume(surface, p);
      run.ok = true;
    } catch (const std::exception& e) {
      run.error = e.what();
    }
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    runs.push_back(std::move(run));
  }
  return runs;
}

}  // namespace skinmesh::volume
