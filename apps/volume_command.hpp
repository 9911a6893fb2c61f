// The `volume` and `compare` subcommands of skinmesh. They follow skinmesh.cpp's pattern: the
// add function registers the subcommand, and when it is parsed its callback stores the runner
// (returning the exit code) in `selected`.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace skinmesh::apps {

// skinmesh volume MOLECULE -o mesh.vtu [-o mesh.msh ...] [--report report.json]: surface and
// volume mesh, the mesh files, and the report.
void add_volume_command(CLI::App& app, std::function<int()>& selected);

// skinmesh compare MOLECULE: every backend of the table at the same targets, one table side by
// side and a dihedral-angle histogram (SVG) of all of them.
void add_compare_command(CLI::App& app, std::function<int()>& selected);

}  // namespace skinmesh::apps
