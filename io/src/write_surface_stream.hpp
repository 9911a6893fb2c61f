// Helpers the stream-based surface writers share: an atomically written output stream,
// round-trip number formatting for the text formats and little-endian values for the binary
// ones. Internal to skinmesh_io.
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

// The three coordinates of p as put_number writes them, separated by single spaces.
void put_point(std::ostream& out, const std::array<double, 3>& p);

// Writes value's bytes least significant first, whatever the host's byte order.
template <class T>
void put_little_endian(std::ostream& out, T value) {
  static_assert(std::is_arithmetic_v<T>, "numbers only");
  using Bits = std::conditional_t<
      sizeof(T) == 1, std::uint8_t,
      std::conditional_t<sizeof(T) == 2, std::uint16_t,
                         std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;
  static_assert(sizeof(Bits) == sizeof(T), "unsupported size");
  Bits bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  char bytes[sizeof(T)];
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    bytes[i] = static_cast<char>(static_cast<std::uint64_t>(bits) >> (8 * i) & 0xFFu);
  }
  out.write(bytes, sizeof bytes);
}

}  // namespace skinmesh::io::detail
