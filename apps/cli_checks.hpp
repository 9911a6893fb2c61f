// Command-line value checks with plain messages ("--probe: must be >= 0, got -1"); CLI11's
// stock range validators print the full range up to DBL_MAX instead.
#pragma once

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

#include "skinmesh/io/surface_mesh_io.hpp"

namespace skinmesh::apps {

// The output folders must exist before the meshing starts: finding out at the end would throw
// the whole run away.
inline void check_output_folder(const std::string& path) {
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (!folder.empty() && !std::filesystem::is_directory(folder)) {
    throw skinmesh::io::OutputError(path, "folder " + folder.string() + " does not exist");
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
inline CLI::Validator open_unit_interval() {
  return number_check([](double v) { return v > 0.0 && v < 1.0; }, "(0,1)",
                      "must be strictly between 0 and 1");
}

}  // namespace skinmesh::apps
