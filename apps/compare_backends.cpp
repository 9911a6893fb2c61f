#include "compare_backends.hpp"

#include <exception>

#include "stopwatch.hpp"

namespace skinmesh::apps {

std::vector<BackendRun> compare_backends(const surface::RubResult& rub, const volume::VolumeParameters& params,
                                         const std::vector<volume::Backend>& which) {
  std::vector<volume::Backend> order = which;
  if (order.empty()) {
    for (const volume::BackendInfo& info : volume::backends()) order.push_back(info.id);
  }
  std::vector<BackendRun> runs;
  for (volume::Backend backend : order) {
    BackendRun run;
    run.backend = backend;
    volume::VolumeParameters p = params;
    p.backend = backend;
    const Stopwatch clock;
    try {
      run.result = volume::mesh_volume(rub, p);
      run.ok = true;
    } catch (const std::exception& e) {
      run.error = e.what();
    }
    run.seconds = clock.seconds();
    runs.push_back(std::move(run));
  }
  return runs;
}

}  // namespace skinmesh::apps
