// Command-line value checks with plain messages ("--probe: must be >= 0, got -1"); CLI11's
// stock range validators print the full range up to DBL_MAX instead.
#pragma once

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "skinmesh/io/surface_mesh_io.hpp"

namespace skinmesh::apps {

// An option value as the user would type it (1.4, 0.18), not in a report's fixed notation.
inline std::string option_text(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

// The output folders must exist before the meshing starts: finding out at the end would throw
// the whole run away. Outputs are written through symbolic links, so for a link the folder of
// its target counts too.
inline void check_output_folder(const std::string& path) {
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (!folder.empty() && !std::filesystem::is_directory(folder)) {
    throw skinmesh::io::OutputError(path, "folder " + folder.string() + " does not exist");
  }
  std::error_code error;
  if (!std::filesystem::is_symlink(path, error)) return;
  const std::filesystem::path target = std::filesystem::read_symlink(path, error);
  if (error) return;
  const std::filesystem::path resolved = target.is_absolute() ? target : folder / target;
  if (resolved.has_parent_path() && !std::filesystem::is_directory(resolved.parent_path(), error)) {
    throw skinmesh::io::OutputError(path, "it is a link to " + target.string() + ", whose folder " +
                                              resolved.parent_path().string() + " does not exist");
  }
}

// An option of one volume backend given with another would be ignored without a word, which
// looks as if it took effect: refused instead, naming the backend it belongs to.
inline void check_backend_options(const CLI::App& command, const std::string& backend) {
  static const std::pair<std::string, std::string> kOwners[] = {
      {"--tetgen-", "tetgen"}, {"--allow-surface-steiner", "tetgen"}, {"--cgal-", "cgal"},
      {"--no-cgal-", "cgal"},  {"--gmsh-", "gmsh"},                   {"--rub-", "rub"}};
  for (const CLI::Option* option : command.get_options()) {
    if (option->count() == 0) continue;
    const std::string name = option->get_name();
    for (const auto& [prefix, owner] : kOwners) {
      if (name.rfind(prefix, 0) == 0 && owner != backend) {
        throw CLI::ValidationError(name, "is an option of --backend " + owner + ", and this run uses --backend " +
                                             backend + " (leave it out, or choose that backend)");
      }
    }
  }
}

// The most --pieces of a partitioned output (.pvtp, .pvtu): one file per piece, and a typo such
// as --pieces 80000000 would flood the folder.
constexpr int kMaxPieces = 100000;

// --pieces splits a partitioned output only (`extension`: .pvtp or .pvtu, told by partitioned);
// with none among the outputs it would be ignored without a word, so it is refused. A
// partitioned output's pieces need their folder (io::pieces_folder_for): a file of that name
// would fail the run at its very end. pieces is 0 when --pieces was not given.
inline void check_partitioned_outputs(const std::vector<std::string>& outputs, int pieces,
                                      bool (*partitioned)(const std::string&), const std::string& extension) {
  std::string whole;
  for (const std::string& path : outputs) {
    if (!partitioned(path)) {
      whole += (whole.empty() ? "'" : ", '") + path + "'";
      continue;
    }
    const std::string folder = io::pieces_folder_for(path);
    std::error_code error;
    if (std::filesystem::exists(folder, error) && !std::filesystem::is_directory(folder, error)) {
      throw CLI::ValidationError("--output", "the folder of its pieces, '" + folder + "', exists and is not a folder");
    }
  }
  if (pieces != 0 && std::none_of(outputs.begin(), outputs.end(), partitioned)) {
    throw CLI::ValidationError("--pieces", "splits a " + extension + " output only, and " + whole +
                                               (outputs.size() == 1 ? " is" : " are") + " written whole (leave it out, or write a " +
                                               extension + ")");
  }
}

// shown: what --help prints after the type, e.g. ">= 0"; requirement: the error message.
inline CLI::Validator number_check(std::function<bool(double)> accept, const std::string& shown,
                                   const std::string& requirement) {
  return CLI::Validator(
      [accept = std::move(accept), requirement](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value) || !std::isfinite(value)) {
          return "not a finite number: " + text;
        }
        if (!accept(value)) return requirement + ", got " + text;
        return {};
      },
      shown);
}

inline CLI::Validator non_negative() {
  return number_check([](double v) { return v >= 0.0; }, "NONNEGATIVE", "must be >= 0");
}

inline CLI::Validator positive() {
  return number_check([](double v) { return v > 0.0; }, "POSITIVE", "must be > 0");
}

// 0 < s < 1 strictly: at s = 0 and s = 1 the skin's quadrics divide by zero.
// --pieces: 1 to kMaxPieces.
inline CLI::Validator pieces_range() {
  return number_check([](double v) { return v >= 1 && v <= kMaxPieces; }, "1.." + std::to_string(kMaxPieces),
                      "must be between 1 and " + std::to_string(kMaxPieces));
}

inline CLI::Validator open_unit_interval() {
  return number_check([](double v) { return v > 0.0 && v < 1.0; }, "(0,1)",
                      "must be strictly between 0 and 1");
}

// --tetgen-switches: TetGen 1.5 ignores letters it does not know, so a typo would pass
// silently. Accepted: its switch letters (tetgen.h, tetgenbehavior), digits and the '.', '/',
// 'e', '+', '-' of their numbers. 'h' (help: TetGen prints and exits) is refused too.
inline CLI::Validator tetgen_switch_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        static const std::string kLetters = "psrqYRwblLmaADidcMXzfenvgkBNEFIJCQVxOoST";
        for (const char c : text) {
          const bool number = std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == '/' || c == '+' || c == '-';
          if (number || kLetters.find(c) != std::string::npos) continue;
          return std::string("unknown TetGen switch '") + c + "' in '" + text + "' (TetGen 1.5 switches: " +
                 kLetters + ", with their numbers)";
        }
        return {};
      },
      "SWITCHES");
}

}  // namespace skinmesh::apps
