#include "vtk_xml_writer.hpp"

#include <zlib.h>

#include <algorithm>
#include <stdexcept>

namespace skinmesh::io::detail {

namespace {

// VTK's default block size; the reader takes any, but the same keeps files alike. A multiple
// of every value size, so a block never splits a value.
constexpr std::size_t kBlockSize = 32768;

// Base64 of a byte sequence given in pieces; finish() pads, as VTK's encoder does at the end
// of the header and of the data. Whole groups of three bytes are encoded into a text buffer
// that goes to the stream in one write: one write per group took most of the time of a .vtp.
class Base64Writer {
 public:
  explicit Base64Writer(std::ostream& out) : out_(out) {}
  void write(const unsigned char* data, std::size_t size) {
    while (size > 0 && count_ != 0) {  // complete the group left over from the last call
      pending_[count_++] = *data++;
      --size;
      if (count_ == 3) put_group(pending_);
    }
    for (; size >= 3; data += 3, size -= 3) put_group(data);
    for (; size > 0; --size) pending_[count_++] = *data++;
    flush_text();
  }
  void finish() {
    if (count_ != 0) {
      const std::size_t n = count_;
      for (std::size_t i = n; i < 3; ++i) pending_[i] = 0;
      put_group(pending_);
      text_[used_ - 1] = '=';
      if (n == 1) text_[used_ - 2] = '=';
    }
    flush_text();
  }

 private:
  void put_group(const unsigned char* g) {
    static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    if (used_ + 4 > sizeof text_) flush_text();
    text_[used_++] = alphabet[g[0] >> 2];
    text_[used_++] = alphabet[((g[0] & 0x03) << 4) | (g[1] >> 4)];
    text_[used_++] = alphabet[((g[1] & 0x0F) << 2) | (g[2] >> 6)];
    text_[used_++] = alphabet[g[2] & 0x3F];
    count_ = 0;
  }
  void flush_text() {
    out_.write(text_, static_cast<std::streamsize>(used_));
    used_ = 0;
  }
  std::ostream& out_;
  unsigned char pending_[3] = {0, 0, 0};
  std::size_t count_ = 0;
  char text_[65536];
  std::size_t used_ = 0;
};

void check(const std::ostream& out) {
  if (!out) throw std::runtime_error("write failed (disk full or I/O error)");
}

// The array's compressed blocks, each produced and compressed in turn, and VTK's header: block
// count, block size, size of a partial last block (0 when full), compressed size of each
// block; all UInt64.
void write_compressed(std::ostream& out, const VtkArray& array) {
  const std::size_t bytes = array.values * array.value_size;
  const std::size_t blocks = (bytes + kBlockSize - 1) / kBlockSize;
  std::vector<std::uint64_t> header = {blocks, kBlockSize, bytes % kBlockSize};
  std::vector<unsigned char> raw(std::min(bytes, kBlockSize));
  std::string compressed;
  // Reserved, not touched: only the pages the compressed bytes fill become resident.
  compressed.reserve(compressBound(bytes) + blocks * 16);
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t begin = b * kBlockSize;
    const std::size_t size = std::min(kBlockSize, bytes - begin);
    array.put(begin / array.value_size, size / array.value_size, raw.data());
    const std::size_t offset = compressed.size();
    uLongf length = compressBound(size);
    compressed.resize(offset + length);
    if (compress2(reinterpret_cast<Bytef*>(&compressed[offset]), &length, raw.data(), size, Z_DEFAULT_COMPRESSION) !=
        Z_OK) {
      throw std::runtime_error("zlib compression failed");
    }
    compressed.resize(offset + length);
    header.push_back(length);
  }
  std::vector<unsigned char> header_bytes(8 * header.size());
  for (std::size_t i = 0; i < header.size(); ++i) store_little_endian(header[i], &header_bytes[8 * i]);
  Base64Writer base64(out);
  base64.write(header_bytes.data(), header_bytes.size());
  base64.finish();
  base64.write(reinterpret_cast<const unsigned char*>(compressed.data()), compressed.size());
  base64.finish();
  check(out);
}

void write_array(std::ostream& out, const VtkArray& array) {
  out << "        <DataArray type=\"" << array.type << "\" Name=\"" << array.name << '"';
  if (array.components != 1) out << " NumberOfComponents=\"" << array.components << '"';
  out << " format=\"binary\">\n          ";
  write_compressed(out, array);
  out << "\n        </DataArray>\n";
  check(out);
}

}  // namespace

VtkArray vtk_array(const std::string& name, const double* values, std::size_t tuples, int components) {
  return vtk_generated_array<double>(name, components, tuples * components,
                                     [values](std::size_t i) { return values[i]; });
}

VtkArray vtk_array(const std::string& name, const int* values, std::size_t count) {
  static_assert(sizeof(int) == 4, "Int32 arrays are written from int");
  return vtk_generated_array<std::int32_t>(name, 1, count, [values](std::size_t i) { return values[i]; });
}

VtkArray vtk_array(const std::string& name, const std::vector<double>& values) {
  return vtk_array(name, values.data(), values.size());
}

VtkArray vtk_array(const std::string& name, const std::vector<int>& values) {
  return vtk_array(name, values.data(), values.size());
}

VtkArray vtk_array(const std::string& name, const std::vector<std::array<double, 3>>& values) {
  static_assert(sizeof(std::array<double, 3>) == 3 * sizeof(double), "points are read as a flat run of doubles");
  return vtk_array(name, values.empty() ? nullptr : values[0].data(), values.size(), 3);
}

VtkArray vtk_constant_array(const std::string& name, std::size_t count, std::uint8_t value) {
  return vtk_generated_array<std::uint8_t>(name, 1, count, [value](std::size_t) { return value; });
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
