// skin_dielectric_maps: the dielectric coefficient of a molecule's skin body on an APBS grid.
//
// Writes the three staggered maps APBS reads with `read diel dx X Y Z end` and uses with
// `usemap diel 1`: eps_in where the point is inside the skin (the surface `skinmesh` meshes,
// same molecule options), eps_out elsewhere, cavities included. APBS evaluates the x map at
// (x_i + h/2, y_j, z_k) and so on, so each map's nodes sit at those shifted points; one node of
// padding on every side keeps APBS's interpolation on the map at the box's faces. With the same
// surface on both sides, a finite-difference solve can be held against the finite-element one.
#include <array>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_checks.hpp"
#include "molecule_input.hpp"
#include "skinmesh/io/molecule.hpp"
#include "skinmesh/io/surface_mesh_io.hpp"
#include "skinmesh/surface/skin_model.hpp"

namespace {

using skinmesh::surface::SkinModel;
using skinmesh::surface::Vec3;

struct Grid {
  std::array<int, 3> dime{};
  std::array<double, 3> centre{};
  std::array<double, 3> length{};
  double spacing(int axis) const { return length[axis] / (dime[axis] - 1); }
  double min(int axis) const { return centre[axis] - 0.5 * length[axis]; }
};

// One staggered map: the grid's nodes shifted by h/2 along `axis`, padded by one node.
void write_map(const SkinModel& model, const Grid& grid, int axis, double eps_in, double eps_out,
               const std::string& temp_path) {
  std::array<int, 3> n{};
  std::array<double, 3> origin{}, h{};
  for (int a = 0; a < 3; ++a) {
    h[a] = grid.spacing(a);
    n[a] = grid.dime[a] + 2;
    origin[a] = grid.min(a) - h[a] + (a == axis ? 0.5 * h[a] : 0.0);
  }
  std::FILE* out = std::fopen(temp_path.c_str(), "w");
  if (!out) throw std::runtime_error("cannot open a temporary file");
  std::fprintf(out, "# skin dielectric map, eps_in %g, eps_out %g, shifted along %c\n", eps_in, eps_out, "xyz"[axis]);
  std::fprintf(out, "object 1 class gridpositions counts %d %d %d\n", n[0], n[1], n[2]);
  std::fprintf(out, "origin %.10e %.10e %.10e\n", origin[0], origin[1], origin[2]);
  std::fprintf(out, "delta %.10e 0 0\ndelta 0 %.10e 0\ndelta 0 0 %.10e\n", h[0], h[1], h[2]);
  std::fprintf(out, "object 2 class gridconnections counts %d %d %d\n", n[0], n[1], n[2]);
  std::fprintf(out, "object 3 class array type double rank 0 items %lld data follows\n",
               static_cast<long long>(n[0]) * n[1] * n[2]);
  char in_text[32], out_text[32];
  std::snprintf(in_text, sizeof in_text, "%g", eps_in);
  std::snprintf(out_text, sizeof out_text, "%g", eps_out);
  long long column = 0;
  skinmesh::surface::CellId hint = -1;
  // OpenDX order as APBS reads it: x slowest, z fastest; the hint follows the z rows.
  for (int i = 0; i < n[0]; ++i) {
    for (int j = 0; j < n[1]; ++j) {
      for (int k = 0; k < n[2]; ++k) {
        const Vec3 p(origin[0] + i * h[0], origin[1] + j * h[1], origin[2] + k * h[2]);
        hint = model.locate(p, hint);
        const bool inside = model.value(p, hint) < 0.0;
        std::fputs(inside ? in_text : out_text, out);
        std::fputc(++column % 3 == 0 ? '\n' : ' ', out);
      }
    }
  }
  if (column % 3 != 0) std::fputc('\n', out);
  std::fprintf(out, "attribute \"dep\" string \"positions\"\n");
  std::fprintf(out, "object \"dielectric map\" class field\ncomponent \"positions\" value 1\n"
                    "component \"connections\" value 2\ncomponent \"data\" value 3\n");
  const bool ok = std::fflush(out) == 0 && !std::ferror(out);
  if (std::fclose(out) != 0 || !ok) throw std::runtime_error("write failed (disk full or I/O error)");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The skin body's dielectric maps for APBS (read diel dx; usemap diel)"};
  skinmesh::apps::MoleculeInput input;
  skinmesh::apps::add_molecule_options(app, input);
  Grid grid;
  double eps_in = 1.0, eps_out = 78.54;
  std::string prefix;
  app.add_option("--dime", grid.dime, "grid points per axis, as APBS's dime")->required()->check(CLI::Range(3, 4097));
  app.add_option("--glen", grid.length, "grid lengths (A), as APBS's glen")->required()->check(CLI::PositiveNumber);
  app.add_option("--gcent", grid.centre, "grid centre (A), as APBS's gcent")->required();
  app.add_option("--eps-in", eps_in, "dielectric inside the skin (1)")->check(CLI::PositiveNumber);
  app.add_option("--eps-out", eps_out, "dielectric outside, cavities included (78.54)")->check(CLI::PositiveNumber);
  app.add_option("-o,--output", prefix, "writes PREFIX-x.dx, PREFIX-y.dx, PREFIX-z.dx")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    std::vector<skinmesh::io::AtomicOutput> maps;
    for (int axis = 0; axis < 3; ++axis) {
      maps.push_back({prefix + "-" + "xyz"[axis] + ".dx", {}});
      skinmesh::apps::check_output_folder(maps.back().path);  // before the work, not after it
      skinmesh::io::check_output_target(maps.back().path);
    }
    const skinmesh::io::Molecule molecule = skinmesh::apps::read_input_molecule(input);
    const auto centres = skinmesh::apps::atom_centres(molecule);
    const SkinModel model = skinmesh::apps::build_skin_model(molecule, centres, input.skin_parameters());
    for (int axis = 0; axis < 3; ++axis) {
      maps[axis].write = [&, axis](const std::string& temp) { write_map(model, grid, axis, eps_in, eps_out, temp); };
    }
    // The three maps appear together or not at all.
    skinmesh::io::write_atomically_together(maps);
  } catch (const std::exception& e) {
    std::cerr << "skin_dielectric_maps: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
