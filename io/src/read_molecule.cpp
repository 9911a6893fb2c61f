// read_molecule(): picks the reader from ReadOptions::format or from the file name.
#include <string>
#include <string_view>

#include "skinmesh/io/read_molecule.hpp"
#include "text_input.hpp"

namespace skinmesh::io {

namespace {

// Lower-case extension after the last '.', ignoring a final ".gz"; "" when there is none.
std::string extension_of(const std::string& path) {
  std::string name = path.substr(path.find_last_of('/') + 1);
  std::string lower = detail::to_lower(name);
  if (lower.size() > 3 && lower.compare(lower.size() - 3, 3, ".gz") == 0) lower.resize(lower.size() - 3);
  std::size_t dot = lower.find_last_of('.');
  return dot == std::string::npos ? std::string() : lower.substr(dot + 1);
}

// Reader format for a file-name extension or a ReadOptions::format value; "" when unknown.
// "pdb1".."pdb9..." are the biological-assembly files of the PDB archive.
std::string format_of(const std::string& name) {
  if (name == "pqr" || name == "xyzr" || name == "pdb" || name == "mmcif") return name;
  if (name == "ent" || (name.size() > 3 && name.compare(0, 3, "pdb") == 0 &&
                        name.find_first_not_of("0123456789", 3) == std::string::npos))
    return "pdb";
  if (name == "cif") return "mmcif";
  return "";
}

}  // namespace

Molecule read_molecule(const std::string& path, const ReadOptions& options) {
  std::string format;
  if (options.format.empty()) {
    std::string extension = extension_of(path);
    format = format_of(extension);
    if (format.empty())
      throw InputError(path, 0, "unknown molecule format " +
                                    (extension.empty() ? std::string("(no extension)") : "'." + extension + "'") +
                                    "; expected .pqr, .pdb, .ent, .cif, .mmcif or .xyzr, optionally .gz, "
                                    "or name the format with --format");
  } else {
    format = format_of(detail::to_lower(options.format));
    if (format.empty())
      throw InputError(path, 0, "unknown molecule format '" + options.format +
                                    "' (--format); expected pqr, pdb, mmcif or xyzr");
  }
  if (format == "pqr") return read_pqr(path, options);
  if (format == "xyzr") return read_xyzr(path, options);
  ReadOptions chosen = options;
  chosen.format = format;  // read_pdb_or_mmcif would otherwise guess again from the name
  return read_pdb_or_mmcif(path, chosen);
}

}  // namespace skinmesh::io
