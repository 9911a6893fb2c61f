#include "molecule_input.hpp"

#include <iostream>
#include <stdexcept>

#include "cli_checks.hpp"

namespace skinmesh::apps {

io::ReadOptions MoleculeInput::read_options() const {
  io::ReadOptions options;
  options.format = format;
  options.keep_water = keep_water;
  options.model = model;
  return options;
}

surface::SkinParameters MoleculeInput::skin_parameters() const {
  surface::SkinParameters params;
  params.probe = probe;
  params.shrink = shrink;
  return params;
}

void add_molecule_options(CLI::App& command, MoleculeInput& input) {
  command
      .add_option("MOLECULE", input.path,
                  "Molecule file: .pqr (radii from the file), .pdb/.ent, .cif/.mmcif (radii "
                  "from the element, Bondi) or .xyzr ('x y z r' per line); each may be .gz")
      ->required();
  command
      .add_option("--format", input.format,
                  "Read the file as this format instead of guessing from its name")
      ->check(CLI::IsMember({"pqr", "pdb", "mmcif", "xyzr"}));
  command.add_flag("--keep-water", input.keep_water,
                   "Keep water molecules (HOH, WAT, ...); by default they are dropped");
  command.add_option("--model", input.model, "Model number to read from a multi-model PDB/mmCIF")
      ->check(positive())
      ->capture_default_str();
  command
      .add_option("--probe", input.probe,
                  "Solvent probe radius added to every atom radius, Angstrom (0 = skin hugs the "
                  "van der Waals atoms)")
      ->check(non_negative())
      ->capture_default_str();
  command
      .add_option("--shrink", input.shrink,
                  "Shrink factor s of the skin, 0 < s < 1; 0.5 makes each atom's sphere patch "
                  "radius r + probe")
      ->check(open_unit_interval())
      ->capture_default_str();
}

io::Molecule read_input_molecule(const MoleculeInput& input) {
  return io::read_molecule(input.path, input.read_options());
}

nlohmann::ordered_json input_json(const MoleculeInput& input, const std::string& format_read, std::size_t atoms_read) {
  return nlohmann::ordered_json{{"path", input.path},   {"format", format_read},       {"format_option", input.format},
                                {"atoms", atoms_read},  {"keep_water", input.keep_water}, {"model", input.model},
                                {"probe", input.probe}, {"shrink", input.shrink}};
}

void print_warnings(const io::Molecule& molecule, const std::string& program) {
  for (const std::string& warning : molecule.warnings) {
    std::cerr << program << ": warning: " << warning << '\n';
  }
}

std::vector<surface::Vec3> atom_centres(const io::Molecule& molecule) {
  std::vector<surface::Vec3> centres;
  centres.reserve(molecule.size());
  for (const auto& p : molecule.positions) centres.emplace_back(p[0], p[1], p[2]);
  return centres;
}

surface::SkinModel build_skin_model(const io::Molecule& molecule, const std::vector<surface::Vec3>& centres,
                                    const surface::SkinParameters& params) {
  try {
    return surface::SkinModel(centres, molecule.radii, params);
  } catch (const std::invalid_argument& e) {
    throw io::InputError(molecule.source, 0, std::string("cannot build a skin: ") + e.what());
  }
}

}  // namespace skinmesh::apps
