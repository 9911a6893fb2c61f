// Helpers the stream-based surface writers share: an atomically written output stream,
// round-trip number formatting for the text formats and little-endian values for the binary
// ones, XML escapes. Internal to skinmesh_io.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <ostream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace skinmesh::io::detail {

// Opens a temporary file next to path, lets fill write to it, checks that every byte reached
// the file and renames it to path (write_atomically); failures throw OutputError naming path.
void write_stream_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill);

// The same for files that belong together (write_atomically_together): all or none appear.
void write_streams_atomically(const std::vector<std::pair<std::string, std::function<void(std::ostream&)>>>& files);

// The shortest decimal text that reads back as the same double, so text formats lose nothing.
void put_number(std::ostream& out, double value);

// Text for XML character data or a double-quoted attribute: & < > " escaped.
std::string xml_escaped(const std::string& text);

// The three coordinates p[0..2] as put_number writes them, separated by single spaces.
void put_point(std::ostream& out, const double* p);
inline void put_point(std::ostream& out, const std::array<double, 3>& p) { put_point(out, p.data()); }

// Stores value's bytes at out, least significant first, whatever the host's byte order.
template <class T>
void store_little_endian(T value, unsigned char* out) {
  static_assert(std::is_arithmetic_v<T>, "numbers only");
  using Bits = std::conditional_t<
      sizeof(T) == 1, std::uint8_t,
      std::conditional_t<sizeof(T) == 2, std::uint16_t,
                         std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;
  static_assert(sizeof(Bits) == sizeof(T), "unsupported size");
  Bits bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out[i] = static_cast<unsigned char>(static_cast<std::uint64_t>(bits) >> (8 * i) & 0xFFu);
  }
}

// Little-endian values gathered in a buffer and handed to the stream 64 KiB at a time: one
// ostream::write per 4-byte value took a third of the time of writing a 10^7-triangle PLY.
// flush() must be called at the end; the destructor does not (it could not report a failure).
class BinaryWriter {
 public:
  explicit BinaryWriter(std::ostream& out) : out_(out) {}
  template <class T>
  void put(T value) {
    if (used_ + sizeof(T) > sizeof buffer_) flush();
    store_little_endian(value, buffer_ + used_);
    used_ += sizeof(T);
  }
  void put_bytes(const char* data, std::size_t size) {
    flush();
    out_.write(data, static_cast<std::streamsize>(size));
  }
  void flush() {
    out_.write(reinterpret_cast<const char*>(buffer_), static_cast<std::streamsize>(used_));
    used_ = 0;
  }

 private:
  std::ostream& out_;
  unsigned char buffer_[65536];
  std::size_t used_ = 0;
};

}  // namespace skinmesh::io::detail
