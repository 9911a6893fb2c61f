// Reader for PDB and mmCIF files (plain or .gz) through gemmi. The files carry no radii:
// atoms get Bondi radii from their element. Waters are dropped, only the first altloc of a
// residue is kept, and one model is read.
#include <gemmi/cif.hpp>
#include <gemmi/mmcif.hpp>
#include <gemmi/pdb.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <exception>
#include <iterator>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "molecule_checks.hpp"
#include "skinmesh/io/read_molecule.hpp"
#include "text_input.hpp"

namespace skinmesh::io {

namespace {

// Radius for elements Bondi (1964) does not list, e.g. Ca, Fe, Mn: a typical heavy-atom
// radius, so that such atoms still occupy space; each use is counted in a warning.
constexpr double kFallbackRadius = 1.8;

enum class CoordinateFormat { pdb, mmcif };

bool ends_with_ci(const std::string& text, std::string_view suffix) {
  return text.size() >= suffix.size() && detail::to_upper(text.substr(text.size() - suffix.size())) == suffix;
}

// Format from ReadOptions::format, else from the extension (.gz ignored), else from the content:
// mmCIF starts with a "data_" block, anything else is taken for PDB (as gemmi does).
CoordinateFormat choose_format(const std::string& path, const ReadOptions& options, const std::string& text) {
  std::string forced = detail::to_upper(options.format);
  if (forced == "PDB") return CoordinateFormat::pdb;
  if (forced == "MMCIF" || forced == "CIF") return CoordinateFormat::mmcif;
  std::string name = ends_with_ci(path, ".GZ") ? path.substr(0, path.size() - 3) : path;
  if (ends_with_ci(name, ".CIF") || ends_with_ci(name, ".MMCIF")) return CoordinateFormat::mmcif;
  if (ends_with_ci(name, ".PDB") || ends_with_ci(name, ".ENT")) return CoordinateFormat::pdb;
  std::size_t first = text.find_first_not_of(" \t\r\n");
  bool cif = first != std::string::npos && detail::to_upper(text.substr(first, 5)) == "DATA_";
  return cif ? CoordinateFormat::mmcif : CoordinateFormat::pdb;
}

// The whole file (plain or gzip) in memory with "\n" line ends, as gemmi parses from memory.
std::string load_text(const std::string& path) {
  detail::LineReader reader(path);
  std::string text;
  std::string_view line;
  while (reader.next(line)) {
    text.append(line);
    text.push_back('\n');
  }
  return text;
}

// The atom an ATOM/HETATM line describes, from its fixed columns, for messages.
detail::AtomLabel pdb_line_label(std::string_view line) {
  detail::AtomLabel label;
  label.name = detail::trim(line.substr(12, 4));
  label.residue_name = detail::trim(line.substr(17, 3));
  label.chain = detail::trim(line.substr(21, 1));
  detail::parse_leading_int(detail::trim(line.substr(22, 4)), label.residue_number);
  return label;
}

// gemmi reads PDB coordinates without checking them ("12.3x" reads as 12.3, "abc" as 0), so
// check the columns 31-54 of an ATOM/HETATM line here, where the line number is known.
void check_pdb_coordinates(std::string_view line, const std::string& path, std::size_t line_number) {
  if (line.size() < 54)
    throw InputError(path, line_number, "ATOM/HETATM line too short (" + std::to_string(line.size()) +
                                            " characters) to hold x y z in columns 31-54");
  static const char* const kAxis[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    std::string_view field = detail::trim(line.substr(30 + 8 * k, 8));
    double value = 0;
    if (!detail::parse_number(field, value))
      throw InputError(path, line_number, std::string(kAxis[k]) + " coordinate '" + std::string(field) +
                                              "' in columns " + std::to_string(31 + 8 * k) + "-" +
                                              std::to_string(38 + 8 * k) + " is not a number");
    if (!std::isfinite(value))
      throw InputError(path, line_number, std::string(kAxis[k]) + " coordinate " + std::string(field) +
                                              " is not a finite number for " + detail::describe(pdb_line_label(line)));
  }
}

// Pre-1996 PDB files end each line with the entry id and a right-justified line serial in
// columns 73-80 ("1HPV 268"); gemmi takes columns 79-80 for a formal charge and rejects "68".
// Only digits and blanks, ending in a digit, in columns 77-80 cannot be an element and a
// charge ("2+"), so they are blanked.
void blank_old_line_serial(char* line, std::size_t length) {
  if (length < 80 || !std::isdigit(static_cast<unsigned char>(line[79]))) return;
  for (std::size_t i = 76; i < 80; ++i)
    if (line[i] != ' ' && !std::isdigit(static_cast<unsigned char>(line[i]))) return;
  for (std::size_t i = 76; i < 80; ++i) line[i] = ' ';
}

// Checks the coordinates of every ATOM/HETATM line and blanks old line serials, in place.
void prepare_pdb_text(std::string& text, const std::string& path) {
  std::size_t line_number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);  // load_text ends every line with '\n'
    std::string_view line(text.data() + start, end - start);
    ++line_number;
    // Same test as gemmi's: the first four letters, in any case.
    std::string record = detail::to_upper(line.substr(0, 4));
    if (record == "ATOM" || record == "HETA") {
      check_pdb_coordinates(line, path, line_number);
      blank_old_line_serial(text.data() + start, end - start);
    }
    start = end + 1;
  }
}

// Appends a column holding value in every row of loop.
void add_loop_column(gemmi::cif::Loop& loop, const std::string& tag, const std::string& value) {
  const std::size_t width = loop.width();
  std::vector<std::string> values;
  values.reserve(loop.values.size() + loop.length());
  for (std::size_t row = 0; row < loop.length(); ++row) {
    auto first = loop.values.begin() + static_cast<std::ptrdiff_t>(row * width);
    values.insert(values.end(), std::make_move_iterator(first),
                  std::make_move_iterator(first + static_cast<std::ptrdiff_t>(width)));
    values.push_back(value);
  }
  loop.tags.push_back(tag);
  loop.values = std::move(values);
}

// gemmi's mmCIF reader needs _atom_site columns that carry nothing we use and that some
// writers leave out (biotite writes no occupancy nor B factor): add them with neutral values.
void complete_atom_site_loop(gemmi::cif::Document& doc) {
  static const std::pair<const char*, const char*> kNeutral[] = {
      {"_atom_site.occupancy", "1"}, {"_atom_site.B_iso_or_equiv", "0"}, {"_atom_site.label_alt_id", "."}};
  if (doc.blocks.empty()) return;
  for (gemmi::cif::Item& item : doc.blocks[0].items) {
    if (item.type != gemmi::cif::ItemType::Loop || !item.loop.has_tag("_atom_site.Cartn_x")) continue;
    for (const auto& [tag, value] : kNeutral)
      if (!item.loop.has_tag(tag)) add_loop_column(item.loop, tag, value);
  }
}

// gemmi silently reads no atoms from an _atom_site loop that lacks a column it needs; name
// the first missing one instead of "no atoms found". "a|b": either column will do.
void check_atom_site_columns(const gemmi::cif::Document& doc, const std::string& path) {
  static const char* const kNeeded[] = {
      "id", "type_symbol", "label_asym_id", "Cartn_x", "Cartn_y", "Cartn_z", "auth_seq_id",
      "label_comp_id|auth_comp_id", "label_atom_id|auth_atom_id"};
  if (doc.blocks.empty()) return;
  for (const gemmi::cif::Item& item : doc.blocks[0].items) {
    if (item.type != gemmi::cif::ItemType::Loop) continue;
    const gemmi::cif::Loop& loop = item.loop;
    const bool atom_site = std::any_of(loop.tags.begin(), loop.tags.end(), [](const std::string& tag) {
      return tag.compare(0, 11, "_atom_site.") == 0;
    });
    if (!atom_site) continue;
    for (const char* needed : kNeeded) {
      const std::string names(needed);
      const std::size_t bar = names.find('|');
      const std::string first = "_atom_site." + names.substr(0, bar);
      const std::string second = bar == std::string::npos ? "" : "_atom_site." + names.substr(bar + 1);
      if (loop.has_tag(first) || (!second.empty() && loop.has_tag(second))) continue;
      throw InputError(path, item.line_number > 0 ? static_cast<std::size_t>(item.line_number) : 0,
                       "the _atom_site loop has no column " + first + (second.empty() ? "" : " (nor " + second + ")") +
                           "; its atoms cannot be read");
    }
  }
}

// Line number in a gemmi error message: "FILE:12:3: ..." (mmCIF) or "Problem in line 12: ..."
// (PDB); 0 when there is none.
std::size_t line_in_gemmi_message(const std::string& message, const std::string& path) {
  std::size_t at = message.find(path + ":");
  if (at != std::string::npos) {
    at += path.size() + 1;
  } else if ((at = message.find("in line ")) != std::string::npos) {
    at += 8;
  } else {
    return 0;
  }
  std::size_t line = 0;
  while (at < message.size() && std::isdigit(static_cast<unsigned char>(message[at])))
    line = line * 10 + static_cast<std::size_t>(message[at++] - '0');
  return line;
}

// Parses text with gemmi; its errors become InputError naming the file (gemmi's own message,
// which often names the line, is kept).
gemmi::Structure parse_structure(const std::string& text, const std::string& path, CoordinateFormat format) {
  try {
    if (format == CoordinateFormat::pdb) return gemmi::read_pdb_from_memory(text.data(), text.size(), path);
    gemmi::cif::Document doc = gemmi::cif::read_memory(text.data(), text.size(), path.c_str());
    check_atom_site_columns(doc, path);
    complete_atom_site_loop(doc);
    return gemmi::make_structure(doc);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& error) {
    const char* kind = format == CoordinateFormat::pdb ? "PDB" : "mmCIF";
    // gemmi's PDB reader counts a line longer than its 80-column buffer as several, so its
    // number can lie past the file's end: then no line is named rather than a wrong one.
    std::size_t line = line_in_gemmi_message(error.what(), path);
    std::string what = error.what();
    if (line > static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1) {
      line = 0;
      const std::string quoted = "Problem in line ";
      if (what.rfind(quoted, 0) == 0 && what.find(": ") != std::string::npos) what.erase(0, what.find(": ") + 2);
    }
    throw InputError(path, line, std::string("cannot read the ") + kind + " file: " + what);
  }
}

// gemmi reads a missing ('?') or non-numeric mmCIF coordinate as NaN; say so rather than
// "nan", which the file does not contain. PDB coordinates were checked on their lines.
void check_mmcif_coordinates(const std::string& path, const std::array<double, 3>& position,
                             const detail::AtomLabel& atom) {
  static const char* const kAxis[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k)
    if (std::isnan(position[k]))
      throw InputError(path, 0, std::string("Cartn_") + kAxis[k] + " is missing or not a number for " +
                                    detail::describe(atom));
}

// True when an atom belongs to an alternative location other than the residue's first one;
// chosen is that first altloc, set by the residue's first atom that has one.
bool other_altloc(char altloc, char& chosen) {
  if (altloc == '\0') return false;  // no alternatives: always kept
  if (chosen == '\0') chosen = altloc;
  return altloc != chosen;
}

// "Ca: 3, Fe: 1" for the warning about elements given the fallback radius.
std::string count_list(const std::map<std::string, std::size_t>& counts) {
  std::string list;
  for (const auto& [name, count] : counts) list += (list.empty() ? "" : ", ") + name + ": " + std::to_string(count);
  return list;
}

// Appends the atoms of one model: waters dropped unless kept, the first altloc of each
// residue kept, radii from the Bondi table.
void add_model_atoms(const gemmi::Model& model, const ReadOptions& options, Molecule& m) {
  std::map<std::string, std::size_t> unlisted;  // element -> atoms given the fallback radius
  for (const gemmi::Chain& chain : model.chains) {
    const gemmi::Residue* previous = nullptr;
    char chosen_altloc = '\0';
    for (const gemmi::Residue& residue : chain.residues) {
      // gemmi splits a residue with two alternative residue types (microheterogeneity) into
      // adjacent residues with the same number: they share the altloc choice.
      if (previous == nullptr || !(previous->seqid == residue.seqid)) chosen_altloc = '\0';
      previous = &residue;
      const bool drop = !options.keep_water && detail::is_water_residue(residue.name);
      const int number = residue.seqid.num.has_value() ? residue.seqid.num.value : 0;
      for (const gemmi::Atom& atom : residue.atoms) {
        if (other_altloc(atom.altloc, chosen_altloc)) {
          ++m.altlocs_skipped;
          continue;
        }
        if (drop) {
          ++m.waters_dropped;
          continue;
        }
        // gemmi's X is its unknown element; the Molecule says "unknown" with an empty string.
        std::string element = atom.element == gemmi::El::X ? std::string() : atom.element.name();
        double radius = bondi_radius(element, NAN);
        if (std::isnan(radius)) {
          radius = kFallbackRadius;
          ++unlisted[element.empty() ? "unknown" : element];
          ++m.radii_defaulted;
        }
        std::array<double, 3> position = {atom.pos.x, atom.pos.y, atom.pos.z};
        detail::AtomLabel label{atom.name, residue.name, chain.name, number, atom.serial, 0};
        check_mmcif_coordinates(m.source, position, label);
        detail::check_atom(m.source, 0, position, radius, options, label);
        m.positions.push_back(position);
        m.radii.push_back(radius);
        m.atom_names.push_back(atom.name);
        m.elements.push_back(element);
        m.residue_names.push_back(residue.name);
        m.residue_numbers.push_back(number);
        m.chains.push_back(chain.name);
      }
    }
  }
  if (!unlisted.empty())
    m.warnings.push_back("no Bondi radius for " + std::to_string(m.radii_defaulted) + " atom" +
                         (m.radii_defaulted == 1 ? "" : "s") + " (" + count_list(unlisted) + "); they were given " +
                         detail::format_number(kFallbackRadius) + " A");
}

}  // namespace

Molecule read_pdb_or_mmcif(const std::string& path, const ReadOptions& options) {
  std::string text = load_text(path);
  CoordinateFormat format = choose_format(path, options, text);
  if (format == CoordinateFormat::pdb) prepare_pdb_text(text, path);
  gemmi::Structure structure = parse_structure(text, path, format);
  text = std::string();  // the text of a large file is no longer needed

  Molecule m;
  m.source = path;
  m.format = format == CoordinateFormat::pdb ? "pdb" : "mmcif";
  const std::string expected = "ATOM/HETATM records or an _atom_site loop";
  // A file without any model has no atoms: say that rather than "model 1 requested".
  if (structure.models.empty()) throw InputError(path, 0, "no atoms found (expected " + expected + ")");
  detail::check_model_exists(path, options.model, structure.models.size());
  if (structure.models.size() > 1)
    m.warnings.push_back("the file has " + std::to_string(structure.models.size()) + " models; read model " +
                         std::to_string(options.model));
  add_model_atoms(structure.models[static_cast<std::size_t>(options.model) - 1], options, m);
  detail::finish_molecule(m, options, expected);
  return m;
}

}  // namespace skinmesh::io
