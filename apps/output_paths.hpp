// The command line's outputs checked against each other and against the inputs before any
// work starts: two names of one file (./s.off and s.off, a hard link, a symlink, the derived
// NAME.boundary.vtp of a .vtu) would make one output overwrite another, or the molecule.
// Character devices (/dev/null, /dev/stdout) are exempt: writing to one twice destroys nothing.
// A failure is a command-line error (CLI::ValidationError, exit code 105).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "skinmesh/io/volume_mesh_io.hpp"

namespace skinmesh::apps {

// Exit code of `surface` and `volume` when their result fails its own checks; with
// --keep-failed it is written all the same, under failed_output_path's name.
constexpr int kExitFailedChecks = 4;

// Where --keep-failed writes a result that fails its checks: "mesh.off" -> "mesh.failed.off".
inline std::string failed_output_path(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path + ".failed";
  return path.substr(0, dot) + ".failed" + path.substr(dot);
}

// An output or input file with the option that named it ("--report", "MOLECULE").
struct NamedPath {
  std::string option;
  std::string path;
};

// Outputs as written: every .vtu (and .pvtu) also writes its boundary file, NAME.boundary.vtp,
// or NAME.boundary.vtu for a second-order mesh (io::write_volume_mesh, io::write_partitioned_vtu).
inline std::vector<NamedPath> with_derived_outputs(const std::vector<NamedPath>& outputs, int order = 1) {
  std::vector<NamedPath> all;
  for (const NamedPath& output : outputs) {
    all.push_back(output);
    const std::string extension = CLI::detail::to_lower(std::filesystem::path(output.path).extension().string());
    if (extension == ".vtu" || extension == ".pvtu")
      all.push_back({output.option + " (its boundary file)", io::boundary_path_for(output.path, order)});
  }
  return all;
}

// order: the volume mesh's geometric order, which names the .vtu's boundary file.
inline void check_output_paths(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& given_outputs,
                               int order = 1) {
  const std::vector<NamedPath> outputs = with_derived_outputs(given_outputs, order);
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const NamedPath& out = outputs[i];
    try {
      io::check_output_target(out.path);
    } catch (const io::OutputError& e) {
      throw CLI::ValidationError(out.option, e.what());
    }
    if (io::is_character_device(out.path)) continue;
    for (const NamedPath& in : inputs) {
      if (io::same_file(out.path, in.path))
        throw CLI::ValidationError(out.option, "'" + out.path + "' is the input file " + in.option + " '" +
                                                   in.path + "'; writing it would destroy the input");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (io::same_file(out.path, outputs[j].path))
        throw CLI::ValidationError(out.option, "'" + out.path + "' is the same file as " + outputs[j].option +
                                                   " '" + outputs[j].path + "'; every output needs its own file");
    }
  }
}

}  // namespace skinmesh::apps
