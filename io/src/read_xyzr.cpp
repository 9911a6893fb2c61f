// Reader for MSMS XYZR files: one "x y z r" line per atom, blank lines and '#' comments allowed.
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "molecule_checks.hpp"
#include "skinmesh/io/read_molecule.hpp"
#include "text_input.hpp"

namespace skinmesh::io {

namespace {

// The line without a '#' comment.
std::string_view strip_comment(std::string_view line) {
  std::size_t hash = line.find('#');
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

// Reads the four numbers of an atom line into xyzr; throws InputError naming what is wrong.
void parse_xyzr_line(const std::vector<std::string_view>& fields, const std::string& path, std::size_t line,
                     double (&xyzr)[4]) {
  static const char* const kNames[4] = {"x coordinate", "y coordinate", "z coordinate", "radius"};
  if (fields.size() != 4)
    throw InputError(path, line, "expected 4 numbers 'x y z r', found " + std::to_string(fields.size()) +
                                     (fields.size() == 1 ? " field" : " fields"));
  for (int k = 0; k < 4; ++k)
    if (!detail::parse_number(fields[k], xyzr[k]))
      throw InputError(path, line, std::string(kNames[k]) + " '" + std::string(fields[k]) +
                                       "' is not a number (expected 'x y z r')");
}

}  // namespace

Molecule read_xyzr(const std::string& path, const ReadOptions& options) {
  // An XYZR file is a single model; asking for another one is an error, not a silent no-op.
  detail::check_model_exists(path, options.model, 1);
  Molecule m;
  m.source = path;
  m.format = "xyzr";
  detail::LineReader reader(path);
  std::string_view line;
  std::vector<std::string_view> fields;
  while (reader.next(line)) {
    detail::split_fields(strip_comment(line), fields);
    if (fields.empty()) continue;
    double xyzr[4];
    parse_xyzr_line(fields, path, reader.line_number(), xyzr);
    std::array<double, 3> position = {xyzr[0], xyzr[1], xyzr[2]};
    detail::AtomLabel label;
    label.index = m.size() + 1;
    detail::check_atom(path, reader.line_number(), position, xyzr[3], options, label);
    m.positions.push_back(position);
    m.radii.push_back(xyzr[3]);
  }
  // XYZR names nothing but positions and radii; the other arrays hold "unknown".
  const std::size_t n = m.size();
  m.atom_names.assign(n, std::string());
  m.elements.assign(n, std::string());
  m.residue_names.assign(n, std::string());
  m.residue_numbers.assign(n, 0);
  m.chains.assign(n, std::string());
  detail::finish_molecule(m, options, "lines of 'x y z r'");
  return m;
}

}  // namespace skinmesh::io
