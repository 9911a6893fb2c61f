// Benchmark helper: the same surface and targets through every backend of the table (or the
// ones asked for), one after the other (never in parallel, so their times are comparable).
// Each backend runs in its own child process (mesh_volume), so one that crashes or fails
// leaves an error in its run and the others still run.
#include <chrono>
#include <exception>

#include "skinmesh/volume/volume.hpp"

namespace skinmesh::volume {

std::vector<BackendRun> compare_backends(const surface::RubResult& rub, const VolumeParameters& params,
                                         const std::vector<Backend>& which) {
  std::vector<Backend> order = which;
  if (order.empty()) {
    for (const BackendInfo& info : backends()) order.push_back(info.id);
  }
  std::vector<BackendRun> runs;
  for (Backend backend : order) {
    BackendRun run;
    run.backend = backend;
    VolumeParameters p = params;
    p.backend = backend;
    const auto start = std::chrono::steady_clock::now();
    try {
      run.result = mesh_volume(rub, p);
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
