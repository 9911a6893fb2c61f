// Atomic output: every file is written under a temporary name in its final folder (so the
// rename stays within one file system and is atomic) and renamed when complete.
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace fs = std::filesystem;

namespace {

// A hidden name in the target's folder, unique per process and call, so concurrent writers
// (threads or processes) never share a temporary file.
fs::path temporary_path(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  const std::string name = "." + target.filename().string() + "." + std::to_string(::getpid()) +
                           "." + std::to_string(counter++) + ".tmp";
  return target.parent_path() / name;
}

void remove_quietly(const fs::path& path) {
  std::error_code ignored;
  fs::remove(path, ignored);
}

}  // namespace

OutputError::OutputError(std::string path, const std::string& reason)
    : std::runtime_error("cannot write " + path + ": " + reason), path_(std::move(path)) {}

void write_atomically(const std::string& path,
                      const std::function<void(const std::string& temp_path)>& write) {
  const fs::path target(path);
  if (target.filename().empty()) throw OutputError(path, "not a file name");
  const fs::path temp = temporary_path(target);
  try {
    write(temp.string());
  } catch (const OutputError&) {
    remove_quietly(temp);
    throw;
  } catch (const std::exception& e) {
    remove_quietly(temp);
    throw OutputError(path, e.what());
  } catch (...) {
    remove_quietly(temp);
    throw;
  }
  std::error_code error;
  fs::rename(temp, target, error);
  if (error) {
    remove_quietly(temp);
    throw OutputError(path, error.message());
  }
}

namespace detail {

void write_stream_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill) {
  write_atomically(path, [&fill](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(std::strerror(errno));
    fill(out);
    out.close();
    // close() flushes; a full disk or an I/O error shows up as a failed stream here.
    if (!out) throw std::runtime_error("write failed (disk full or I/O error)");
  });
}

void put_number(std::ostream& out, double value) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, value);
  out.write(text, result.ptr - text);
}

void put_point(std::ostream& out, const std::array<double, 3>& p) {
  put_number(out, p[0]);
  out << ' ';
  put_number(out, p[1]);
  out << ' ';
  put_number(out, p[2]);
}

}  // namespace detail

void write_text_file(const std::string& path, const std::string& text) {
  detail::write_stream_atomically(path, [&text](std::ostream& out) { out << text; });
}

}  // namespace skinmesh::io
