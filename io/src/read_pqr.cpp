// Reader for PQR files in the APBS sense: ATOM/HETATM lines whose last five numeric fields
// are x y z charge radius. The fields are whitespace-separated, not in fixed columns, and the
// chain id is optional, so a line is read from its end; every other record is ignored.
#include <algorithm>
#include <array>
#include <cctype>
#include <string>
#include <string_view>
#include <vector>

#include "molecule_checks.hpp"
#include "skinmesh/io/read_molecule.hpp"
#include "text_input.hpp"

namespace skinmesh::io {

namespace {

constexpr const char* kLayout = "expected 'ATOM serial name resname [chain] resnum x y z charge radius'";

bool starts_with(std::string_view text, std::string_view prefix) { return text.substr(0, prefix.size()) == prefix; }

// Length of the record name ATOM or HETATM that starts the first field, 0 for other records.
// Writers glue a large serial to the record ("ATOM100000"), hence the digit test.
std::size_t atom_record_length(std::string_view first) {
  for (std::string_view record : {std::string_view("HETATM"), std::string_view("ATOM")})
    if (starts_with(first, record) &&
        (first.size() == record.size() || std::isdigit(static_cast<unsigned char>(first[record.size()]))))
      return record.size();
  return 0;
}

// Splits a field into the numbers glued in it ("-6.406-15.469" holds two); false when the
// field is not made of numbers only. starts receives where each number begins.
bool split_glued_numbers(std::string_view field, std::vector<double>& numbers, std::vector<std::size_t>& starts) {
  numbers.clear();
  starts.clear();
  std::size_t at = 0;
  while (at < field.size()) {
    double value = 0;
    std::size_t used = detail::parse_leading_number(field.substr(at), value);
    if (used == 0) return false;
    numbers.push_back(value);
    starts.push_back(at);
    at += used;
  }
  return !numbers.empty();
}

// Takes x y z charge radius off the end of fields; the fields before them are left.
void take_last_five_numbers(std::vector<std::string_view>& fields, const std::string& path, std::size_t line,
                            double (&values)[5]) {
  static const char* const kNames[5] = {"x coordinate", "y coordinate", "z coordinate", "charge", "radius"};
  std::vector<double> numbers;
  std::vector<std::size_t> starts;
  int missing = 5;  // values[missing - 1] is the next to fill, from the radius backwards
  while (missing > 0) {
    if (fields.size() <= 1)
      throw InputError(path, line, "too few fields in the atom line; " + std::string(kLayout));
    std::string_view field = fields.back();
    if (!split_glued_numbers(field, numbers, starts))
      throw InputError(path, line, std::string(kNames[missing - 1]) + " '" + std::string(field) +
                                       "' is not a number; " + kLayout);
    std::size_t piece = numbers.size();
    while (piece > 0 && missing > 0) values[--missing] = numbers[--piece];
    if (piece > 0)
      fields.back() = field.substr(0, starts[piece]);  // glued to the front fields: leave them
    else
      fields.pop_back();
  }
}

// A chain id glued to a 4-digit residue number ("A1000"), as column-aligned writers make
// them: moves the letters from number to chain.
void split_glued_chain(std::string_view& number, std::string_view& chain) {
  std::size_t letters = 0;
  while (letters < number.size() && std::isalpha(static_cast<unsigned char>(number[letters]))) ++letters;
  if (letters == 0 || letters == number.size()) return;  // a plain number, or not a number at all
  chain = number.substr(0, letters);
  number.remove_prefix(letters);
}

struct PqrLabels {
  std::string_view name, residue_name, chain;
  int residue_number = 0;
};

// Reads name, residue name, optional chain and residue number from the fields before the
// numbers: record [serial] name resname [chain] resnum. record_length: see atom_record_length.
// A line one number short (no radius) has its residue number read as the x coordinate and a
// name as the residue number; total_fields lets the message say what is really wrong.
std::string too_few_fields(std::size_t total_fields) {
  return "the line has " + std::to_string(total_fields) +
         " fields, too few numbers after the residue name for 'resnum x y z charge radius': is the radius (or the "
         "charge) missing? " + std::string(kLayout);
}

PqrLabels read_labels(const std::vector<std::string_view>& fields, std::size_t record_length,
                      std::size_t total_fields, const std::string& path, std::size_t line) {
  std::vector<std::string_view> rest;
  if (fields[0].size() > record_length) rest.push_back(fields[0].substr(record_length));  // glued serial
  rest.insert(rest.end(), fields.begin() + 1, fields.end());
  if (rest.size() < 4) {
    if (total_fields < 10) throw InputError(path, line, too_few_fields(total_fields));
    throw InputError(path, line, "found " + std::to_string(rest.size()) +
                                     " fields between the record name and the coordinates; " + kLayout);
  }
  PqrLabels labels;
  labels.name = rest[1];
  labels.residue_name = rest[2];
  std::string_view number = rest.size() >= 5 ? rest[4] : rest[3];
  if (rest.size() >= 5)
    labels.chain = rest[3];
  else
    split_glued_chain(number, labels.chain);
  // parse_leading_int: an insertion code may follow the number ("52A").
  if (!detail::parse_leading_int(number, labels.residue_number)) {
    if (rest.size() == 4 && total_fields < 11) throw InputError(path, line, too_few_fields(total_fields));
    throw InputError(path, line, "residue number '" + std::string(number) + "' is not an integer; " + kLayout);
  }
  return labels;
}

// Appends one PQR atom to every array of the molecule.
void add_atom(Molecule& m, const PqrLabels& labels, const double (&values)[5]) {
  m.positions.push_back({values[0], values[1], values[2]});
  m.charges.push_back(values[3]);
  m.radii.push_back(values[4]);
  m.atom_names.emplace_back(labels.name);
  m.elements.emplace_back();  // PQR has no element column
  m.residue_names.emplace_back(labels.residue_name);
  m.residue_numbers.push_back(labels.residue_number);
  m.chains.emplace_back(labels.chain);
}

}  // namespace

Molecule read_pqr(const std::string& path, const ReadOptions& options) {
  Molecule m;
  m.source = path;
  m.format = "pqr";
  detail::LineReader reader(path);
  std::string_view line;
  std::vector<std::string_view> fields;
  // Atoms before any MODEL record belong to model 1; PQR files rarely have MODEL records.
  std::size_t models_seen = 0;
  std::size_t current_model = 1;
  while (reader.next(line)) {
    detail::split_fields(line, fields);
    if (fields.empty()) continue;
    if (fields[0] == "MODEL") {
      current_model = ++models_seen;
      continue;
    }
    std::size_t record_length = atom_record_length(fields[0]);
    if (record_length == 0 || current_model != static_cast<std::size_t>(options.model)) continue;

    double values[5];
    const std::size_t total_fields = fields.size();
    take_last_five_numbers(fields, path, reader.line_number(), values);
    PqrLabels labels = read_labels(fields, record_length, total_fields, path, reader.line_number());
    detail::AtomLabel label{labels.name, labels.residue_name, labels.chain, labels.residue_number, 0, 0};
    detail::check_atom(path, reader.line_number(), {values[0], values[1], values[2]}, values[4], options, label);
    detail::check_charge(path, reader.line_number(), values[3], label);
    if (!options.keep_water && detail::is_water_residue(labels.residue_name)) {
      ++m.waters_dropped;
      continue;
    }
    add_atom(m, labels, values);
  }
  detail::check_model_exists(path, options.model, std::max<std::size_t>(models_seen, 1));
  detail::finish_molecule(m, options, "ATOM/HETATM records");
  return m;
}

}  // namespace skinmesh::io
