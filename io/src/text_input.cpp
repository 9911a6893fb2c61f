// Line reading (plain or gzip) and locale-independent number parsing for the readers.
#include "text_input.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "skinmesh/io/molecule.hpp"

namespace skinmesh::io::detail {

namespace {

constexpr std::size_t kChunk = 1 << 18;  // bytes per gzread; large chunks make 10^6 atoms fast

gzFile as_gz(void* file) { return static_cast<gzFile>(file); }

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

// Opens path for reading; gzopen reads uncompressed files transparently.
gzFile open_text_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw InputError(path, 0, "cannot open the file: it does not exist");
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path, 0, "cannot open the file: it is a directory");
  errno = 0;
  gzFile file = gzopen(path.c_str(), "rb");
  if (file == nullptr) {
    std::string reason = errno != 0 ? std::strerror(errno) : "out of memory";
    throw InputError(path, 0, "cannot open the file: " + reason);
  }
  gzbuffer(file, kChunk);
  return file;
}

}  // namespace

LineReader::LineReader(const std::string& path)
    : path_(path), file_(open_text_file(path)), buffer_(kChunk) {}

LineReader::~LineReader() { gzclose(as_gz(file_)); }

// Moves the unread tail to the front of the buffer and appends the next chunk of the file.
bool LineReader::read_more() {
  if (at_eof_) return false;
  std::size_t unread = end_ - begin_;
  if (begin_ > 0) std::memmove(buffer_.data(), buffer_.data() + begin_, unread);
  begin_ = 0;
  end_ = unread;
  // A line longer than the buffer: grow it rather than split the line.
  if (buffer_.size() - end_ < kChunk / 2) buffer_.resize(buffer_.size() * 2);
  int got = gzread(as_gz(file_), buffer_.data() + end_, static_cast<unsigned>(buffer_.size() - end_));
  if (got < 0) {
    int code = 0;
    const char* reason = gzerror(as_gz(file_), &code);
    throw InputError(path_, line_number_ + 1,
                     std::string("cannot read the file (") + (code == Z_ERRNO ? std::strerror(errno) : reason) +
                         "); is a .gz file truncated or corrupt?");
  }
  if (got == 0) {
    // zlib hands out what a truncated .gz holds and reports Z_BUF_ERROR only at its end.
    int code = 0;
    gzerror(as_gz(file_), &code);
    if (code == Z_BUF_ERROR)
      throw InputError(path_, line_number_ + 1, "the .gz file ends in the middle of its data; is it truncated or corrupt?");
    at_eof_ = true;
  }
  end_ += static_cast<std::size_t>(got);
  return got > 0;
}

bool LineReader::next(std::string_view& line) {
  std::size_t searched = begin_;
  for (;;) {
    const char* start = buffer_.data() + begin_;
    const void* newline = std::memchr(buffer_.data() + searched, '\n', end_ - searched);
    std::size_t length = 0;
    if (newline != nullptr) {
      length = static_cast<std::size_t>(static_cast<const char*>(newline) - start);
      begin_ += length + 1;
    } else {
      std::size_t unread = end_ - begin_;
      if (read_more()) {
        searched = unread;  // read_more() moved the unread bytes to the front
        continue;
      }
      // End of file: what is left is a last line without a line end.
      start = buffer_.data() + begin_;  // read_more() may have moved the bytes
      length = end_ - begin_;
      if (length == 0) return false;
      begin_ = end_;
    }
    if (length > 0 && start[length - 1] == '\r') --length;  // CRLF files (Windows editors)
    line = std::string_view(start, length);
    ++line_number_;
    if (line_number_ == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);  // UTF-8 BOM
    return true;
  }
}

void split_fields(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    std::size_t start = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && is_blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_blank(text.back())) text.remove_suffix(1);
  return text;
}

std::size_t parse_leading_number(std::string_view text, double& value) {
  // std::from_chars does not accept a leading '+', which some writers emit.
  std::size_t skip = (text.size() > 1 && text[0] == '+' && text[1] != '-' && text[1] != '+') ? 1 : 0;
  const char* first = text.data() + skip;
  auto [end, error] = std::from_chars(first, text.data() + text.size(), value);
  if (error != std::errc()) return 0;
  return static_cast<std::size_t>(end - text.data());
}

bool parse_number(std::string_view text, double& value) {
  return !text.empty() && parse_leading_number(text, value) == text.size();
}

bool parse_leading_int(std::string_view text, int& value) {
  const char* first = text.data() + ((text.size() > 1 && text[0] == '+') ? 1 : 0);
  auto result = std::from_chars(first, text.data() + text.size(), value);
  return result.ec == std::errc();
}

std::string to_upper(std::string_view text) {
  std::string upper(text);
  for (char& c : upper)
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  return upper;
}

std::string to_lower(std::string_view text) {
  std::string lower(text);
  for (char& c : lower)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return lower;
}

std::string format_number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

bool is_water_residue(std::string_view residue_name) {
  // PDB (HOH, DOD), AMBER (WAT), GROMACS (SOL), CHARMM (TIP3), and other common water models.
  static const std::array<std::string_view, 16> kWaters = {
      "HOH", "WAT", "H2O", "DOD", "D2O", "HOD", "SOL", "TIP", "TIP3",
      "TIP4", "TIP5", "T3P", "T4P", "T5P", "SPC", "SPCE"};
  std::string name = to_upper(trim(residue_name));
  return std::find(kWaters.begin(), kWaters.end(), name) != kWaters.end();
}

}  // namespace skinmesh::io::detail
