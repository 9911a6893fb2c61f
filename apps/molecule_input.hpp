// The molecule input options every skinmesh subcommand shares (file, format, waters, model,
// probe and shrink), the step that turns them into a Molecule and skin parameters, and their
// part of the JSON reports.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "skinmesh/io/molecule.hpp"
#include "skinmesh/io/read_molecule.hpp"
#include "skinmesh/surface/skin_model.hpp"

namespace skinmesh::apps {

struct MoleculeInput {
  std::string path;
  std::string format;  // "" = from the file name
  bool keep_water = false;
  int model = 1;
  double probe = 1.4;
  double shrink = 0.5;

  io::ReadOptions read_options() const;
  surface::SkinParameters skin_parameters() const;
};

// Adds the positional MOLECULE and --format, --keep-water, --model, --probe, --shrink.
void add_molecule_options(CLI::App& command, MoleculeInput& input);

// Reads the molecule; InputError (naming file and line) propagates to the caller.
io::Molecule read_input_molecule(const MoleculeInput& input);

// The atom centres as the skin model takes them.
std::vector<surface::Vec3> atom_centres(const io::Molecule& molecule);

// The skin model of the molecule's atoms. The model's constructor rejects inputs that leave no
// ball (every atom of radius 0 with probe 0) with std::invalid_argument; that is the input's
// fault, so it is rethrown as an InputError against the file.
surface::SkinModel build_skin_model(const io::Molecule& molecule, const std::vector<surface::Vec3>& centres,
                                    const surface::SkinParameters& params);

// The "input" object of every JSON report (info, surface, volume, compare): the molecule
// input options as given (`format_option` is --format, "" for the file name's) and what was
// read (`format` the format actually read, `atoms` the atoms kept after the reader's merges
// and drops).
nlohmann::ordered_json input_json(const MoleculeInput& input, const std::string& format_read, std::size_t atoms_read);

// Prints the reader's warnings (merged duplicates, dropped waters, ...) to stderr.
void print_warnings(const io::Molecule& molecule, const std::string& program);

}  // namespace skinmesh::apps
