// InputError: an error in an input file, located by file name and 1-based line number.
#include "skinmesh/io/molecule.hpp"

#include <utility>

namespace skinmesh::io {

namespace {

// "FILE:LINE: message", or "FILE: message" when no line applies (line 0): a ":0" would
// suggest a line that does not exist.
std::string located_message(const std::string& file, std::size_t line, const std::string& message) {
  if (line == 0) return file + ": " + message;
  return file + ":" + std::to_string(line) + ": " + message;
}

}  // namespace

InputError::InputError(std::string file, std::size_t line, const std::string& message)
    : std::runtime_error(located_message(file, line, message)), file_(std::move(file)), line_(line) {}

}  // namespace skinmesh::io
