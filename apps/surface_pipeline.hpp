// The surface pipeline every program runs: molecule -> skin model -> topology -> RUB surface,
// each phase timed (and shown as a progress line when asked).
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>

#include "progress.hpp"
#include "skinmesh/io/molecule.hpp"
#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/topology.hpp"

namespace skinmesh::apps {

struct SurfacePipelineSeconds {
  double model = 0.0, topology = 0.0, mesh = 0.0;
  double total() const { return model + topology + mesh; }
};

// The process's peak resident memory (peak_memory.hpp) when each phase ended, in MB: each figure
// covers that phase and all before it, so a step from one to the next is the phase's own growth.
struct SurfacePipelinePeaks {
  double model = 0.0, topology = 0.0, mesh = 0.0;
};

struct SkinSurface {
  std::size_t balls = 0;  // atoms with a skin ball (SkinModel::num_balls)
  surface::SkinTopology topology;
  surface::RubResult rub;  // the mesh, with the mesher's retained triangulation and warnings
  SurfacePipelineSeconds seconds;
  SurfacePipelinePeaks peak_mb;
  std::optional<surface::SkinModel> model;  // with SurfacePipelineHooks::keep_model only
};

struct SurfacePipelineHooks {
  // Shows "building the skin model", "computing the topology", "meshing the surface"; may be
  // null (the phases are timed all the same).
  Progress* progress = nullptr;
  // Called with the model before any further work (e.g. size_guard's check_run_size); may throw.
  std::function<void(const surface::SkinModel&)> check_model;
  // Keep the skin model in the result (curved volume meshes project onto it).
  bool keep_model = false;
  // Meshes in place of rub_mesh (the block jobs' plan, job and merge, block_jobs.hpp), under
  // the phase name mesh_phase; empty: rub_mesh.
  std::function<surface::RubResult(const surface::SkinModel&, const surface::SkinTopology&,
                                   const surface::RubParameters&)>
      mesh;
  std::string mesh_phase = "meshing the surface";
};

// Builds the skin model of the molecule's atoms (build_skin_model: no ball is an InputError),
// its topology and the RUB mesh of its surface. The model is gone when this returns, unless
// hooks.keep_model.
SkinSurface mesh_molecule_surface(const io::Molecule& molecule, const surface::SkinParameters& skin,
                                  const surface::RubParameters& rub, const SurfacePipelineHooks& hooks = {});

}  // namespace skinmesh::apps
