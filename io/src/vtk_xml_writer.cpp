#include "vtk_xml_writer.hpp"

#include <zlib.h>

#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "write_surface_stream.hpp"

namespace skinmesh::io::detail {

namespace {

// VTK's default block size; the reader takes any, but the same keeps files alike.
constexpr std::size_t kBlockSize = 32768;

template <class T>
std::string little_endian_bytes(const T* values, std::size_t count) {
  std::string bytes;
  bytes.reserve(count * sizeof(T));
  for (std::size_t i = 0; i < count; ++i) {
    using Bits = std::conditional_t<sizeof(T) == 1, std::uint8_t,
                                    std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
    static_assert(sizeof(Bits) == sizeof(T), "unsupported size");
    Bits bits = 0;
    std::memcpy(&bits, &values[i], sizeof bits);
    for (std::size_t k = 0; k < sizeof(T); ++k) bytes.push_back(static_cast<char>((bits >> (8 * k)) & 0xFFu));
  }
  return bytes;
}

// Base64 of a byte sequence given in pieces; finish() pads, as VTK's encoder does at the end
// of the header and of the data.
class Base64Writer {
 public:
  explicit Base64Writer(std::ostream& out) : out_(out) {}
  void write(const unsigned char* data, std::size_t size) {
    for (std::size_t i = 0; i < size; ++i) {
      pending_[count_++] = data[i];
      if (count_ == 3) flush_group();
    }
  }
  void finish() {
    if (count_ == 0) return;
    const std::size_t n = count_;
    for (std::size_t i = n; i < 3; ++i) pending_[i] = 0;
    count_ = 3;
    char text[4];
    encode(text);
    if (n == 1) text[2] = '=';
    text[3] = '=';
    out_.write(text, 4);
    count_ = 0;
  }

 private:
  void encode(char* text) const {
    static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    text[0] = alphabet[pending_[0] >> 2];
    text[1] = alphabet[((pending_[0] & 0x03) << 4) | (pending_[1] >> 4)];
    text[2] = alphabet[((pending_[1] & 0x0F) << 2) | (pending_[2] >> 6)];
    text[3] = alphabet[pending_[2] & 0x3F];
  }
  void flush_group() {
    char text[4];
    encode(text);
    out_.write(text, 4);
    count_ = 0;
  }
  std::ostream& out_;
  unsigned char pending_[3] = {0, 0, 0};
  std::size_t count_ = 0;
};

void check(const std::ostream& out) {
  if (!out) throw std::runtime_error("write failed (disk full or I/O error)");
}

// The compressed blocks of one array and VTK's header: block count, block size, size of a
// partial last block (0 when full), compressed size of each block; all UInt64.
void write_compressed(std::ostream& out, const std::string& bytes) {
  const std::size_t blocks = (bytes.size() + kBlockSize - 1) / kBlockSize;
  std::vector<std::string> compressed(blocks);
  std::vector<std::uint64_t> header = {blocks, kBlockSize, bytes.size() % kBlockSize};
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t begin = b * kBlockSize;
    const std::size_t size = std::min(kBlockSize, bytes.size() - begin);
    uLongf length = compressBound(size);
    compressed[b].resize(length);
    if (compress2(reinterpret_cast<Bytef*>(&compressed[b][0]), &length,
                  reinterpret_cast<const Bytef*>(bytes.data() + begin), size, Z_DEFAULT_COMPRESSION) != Z_OK) {
      throw std::runtime_error("zlib compression failed");
    }
    compressed[b].resize(length);
    header.push_back(length);
  }
  const std::string header_bytes = little_endian_bytes(header.data(), header.size());
  Base64Writer base64(out);
  base64.write(reinterpret_cast<const unsigned char*>(header_bytes.data()), header_bytes.size());
  base64.finish();
  for (const std::string& block : compressed) {
    base64.write(reinterpret_cast<const unsigned char*>(block.data()), block.size());
    check(out);
  }
  base64.finish();
}

void write_array(std::ostream& out, const VtkArray& array) {
  out << "        <DataArray type=\"" << array.type << "\" Name=\"" << array.name << '"';
  if (array.components != 1) out << " NumberOfComponents=\"" << array.components << '"';
  out << " format=\"binary\">\n          ";
  write_compressed(out, array.bytes);
  out << "\n        </DataArray>\n";
  check(out);
}

}  // namespace

VtkArray vtk_array(const std::string& name, const std::vector<double>& values) {
  return {name, "Float64", 1, little_endian_bytes(values.data(), values.size())};
}

VtkArray vtk_array(const std::string& name, const std::vector<int>& values) {
  static_assert(sizeof(int) == 4, "Int32 arrays are written from int");
  return {name, "Int32", 1, little_endian_bytes(values.data(), values.size())};
}

VtkArray vtk_array(const std::string& name, const std::vector<std::array<double, 3>>& values) {
  return {name, "Float64", 3, little_endian_bytes(values.empty() ? nullptr : values[0].data(), 3 * values.size())};
}

VtkArray vtk_int64_array(const std::string& name, const std::vector<std::int64_t>& values) {
  return {name, "Int64", 1, little_endian_bytes(values.data(), values.size())};
}

VtkArray vtk_uint8_array(const std::string& name, const std::vector<std::uint8_t>& values) {
  return {name, "UInt8", 1, little_endian_bytes(values.data(), values.size())};
}

void write_vtk_xml(std::ostream& out, const char* dataset, const std::string& piece_attributes,
                   const std::vector<VtkSection>& sections) {
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"" << dataset
      << "\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" "
         "compressor=\"vtkZLibDataCompressor\">\n  <"
      << dataset << ">\n    <Piece " << piece_attributes << ">\n";
  for (const VtkSection& section : sections) {
    out << "      <" << section.tag << (section.attributes.empty() ? "" : " ") << section.attributes << ">\n";
    for (const VtkArray& array : section.arrays) write_array(out, array);
    out << "      </" << section.tag << ">\n";
  }
  out << "    </Piece>\n  </" << dataset << ">\n</VTKFile>\n";
  out.flush();
  check(out);
}

}  // namespace skinmesh::io::detail
