// Internal helpers shared by the readers: a line reader for plain and gzipped text, number
// parsing that does not depend on the C locale, and small string utilities.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace skinmesh::io::detail {

// Reads a text file line by line, plain or gzip-compressed (zlib detects which), without
// the line end ("\n" or "\r\n"). Throws InputError when the file cannot be opened or read.
class LineReader {
 public:
  explicit LineReader(const std::string& path);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  // Next line; false at the end of the file. The view is valid until the next call.
  bool next(std::string_view& line);
  // 1-based number of the line last returned by next().
  std::size_t line_number() const { return line_number_; }

 private:
  bool read_more();

  std::string path_;
  void* file_;  // gzFile, kept opaque so that zlib.h stays out of this header
  std::vector<char> buffer_;
  std::size_t begin_ = 0;  // first unread byte in buffer_
  std::size_t end_ = 0;    // one past the last valid byte in buffer_
  bool at_eof_ = false;
  std::size_t line_number_ = 0;
};

// Whitespace-separated fields of a line, into fields (reused to spare allocations).
void split_fields(std::string_view line, std::vector<std::string_view>& fields);

// The text without leading and trailing blanks.
std::string_view trim(std::string_view text);

// Parses all of text as a decimal number; a leading '+' is allowed, "nan" and "inf" are
// accepted (and rejected later, with a clearer message, by the molecule checks).
bool parse_number(std::string_view text, double& value);

// Parses the longest number at the start of text; returns its length, 0 when there is none.
std::size_t parse_leading_number(std::string_view text, double& value);

// Parses an integer at the start of text (e.g. "52" of the residue number "52A");
// false when text does not start with one.
bool parse_leading_int(std::string_view text, int& value);

// Upper-case and lower-case copies (ASCII).
std::string to_upper(std::string_view text);
std::string to_lower(std::string_view text);

// Shortest decimal form of a value for messages: -1.2, 12.5, nan.
std::string format_number(double value);

// True for residue names of water models: HOH, WAT, H2O, DOD, SOL, TIP3, SPC, ...
bool is_water_residue(std::string_view residue_name);

}  // namespace skinmesh::io::detail
