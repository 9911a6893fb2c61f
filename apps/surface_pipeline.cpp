#include "surface_pipeline.hpp"

#include <string>
#include <vector>

#include "molecule_input.hpp"
#include "peak_memory.hpp"
#include "stopwatch.hpp"

namespace skinmesh::apps {

namespace {

// Times one phase, on the progress line when there is one.
class Phase {
 public:
  Phase(Progress* progress, const std::string& name) : progress_(progress) {
    if (progress_ != nullptr) progress_->begin(name);
  }
  double end() {
    const double seconds = clock_.seconds();
    return progress_ != nullptr ? progress_->end() : seconds;
  }

 private:
  Progress* progress_;
  Stopwatch clock_;
};

}  // namespace

SkinSurface mesh_molecule_surface(const io::Molecule& molecule, const surface::SkinParameters& skin,
                                  const surface::RubParameters& rub, const SurfacePipelineHooks& hooks) {
  SkinSurface result;
  const std::vector<surface::Vec3> centres = atom_centres(molecule);

  Phase model_phase(hooks.progress, "building the skin model");
  std::optional<surface::SkinModel> built;
  built.emplace(build_skin_model(molecule, centres, skin));
  const surface::SkinModel& model = *built;
  result.seconds.model = model_phase.end();
  result.peak_mb.model = peak_memory_mb();
  result.balls = model.num_balls();
  if (hooks.check_model) hooks.check_model(model);

  Phase topology_phase(hooks.progress, "computing the topology");
  result.topology = surface::compute_topology(model);
  result.seconds.topology = topology_phase.end();
  result.peak_mb.topology = peak_memory_mb();

  Phase mesh_phase(hooks.progress, hooks.mesh_phase);
  result.rub = hooks.mesh ? hooks.mesh(model, result.topology, rub) : surface::rub_mesh(model, result.topology, rub);
  result.seconds.mesh = mesh_phase.end();
  result.peak_mb.mesh = peak_memory_mb();
  if (hooks.keep_model) result.model = std::move(built);
  return result;
}

}  // namespace skinmesh::apps
