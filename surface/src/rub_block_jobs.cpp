// Block jobs: the in-process blocks of rub_blocks.cpp, run one block per call with the results of
// its finished neighbours passed in as bytes. The job and the merge call what mesh_in_blocks
// calls (sample_block_first, finish_blocks, mesh_or_fall_back), so the mesh is the same.
#include "skinmesh/surface/rub_block_jobs.hpp"

#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "rub_blocks.hpp"

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "block results are written little-endian, as in memory");

namespace skinmesh::surface {

namespace {

using rub::BlockLayout;
using rub::BlockSamples;

// "SKINMESH BLOCK" and a format number; the end marker catches a truncated file.
constexpr char kMagic[16] = {'S', 'K', 'I', 'N', 'M', 'E', 'S', 'H', ' ', 'B', 'L', 'O', 'C', 'K', '\0', '\1'};
constexpr std::uint64_t kEndMarker = 0x4b434f4c42444e45ull;  // "ENDBLOCK"

BlockLayout layout_of(const SkinModel& skin, const BlockGrid& grid) { return rub::layout_with_cuts(skin, grid.cuts); }

// The grid's numbering, colours and neighbours alone (no reaches: those need the skin).
BlockLayout numbering_of(const BlockGrid& grid) {
  BlockLayout layout;
  layout.cuts = grid.cuts;
  return layout;
}

// FNV-1a over the bytes of plain values.
class Fingerprint {
 public:
  template <class T>
  void add(const T& value) {
    static_assert(std::is_trivially_copyable<T>::value, "plain values only");
    const auto* bytes = reinterpret_cast<const unsigned char*>(&value);
    for (std::size_t i = 0; i < sizeof(T); ++i) hash_ = (hash_ ^ bytes[i]) * 0x100000001b3ull;
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ull;
};

// Appends plain values and arrays of them to a byte string.
class Writer {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable<T>::value, "plain values only");
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  template <class T>
  void put_array(const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable<T>::value, "plain values only");
    put<std::uint64_t>(values.size());
    if (!values.empty()) bytes_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  }
  // Points as three doubles each.
  void put_points(const std::vector<Vec3>& points) {
    put<std::uint64_t>(points.size());
    for (const Vec3& p : points) {
      put(p.x());
      put(p.y());
      put(p.z());
    }
  }
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

// Reads what Writer wrote, refusing to read past the end.
class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    T value;
    need(sizeof(T));
    std::memcpy(&value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  template <class T>
  std::vector<T> get_array() {
    static_assert(std::is_trivially_copyable<T>::value, "plain values only");
    const std::uint64_t n = get<std::uint64_t>();
    if (n > (bytes_.size() - at_) / sizeof(T)) throw BlockJobError("block result truncated (an array runs past its end)");
    std::vector<T> values(static_cast<std::size_t>(n));
    if (n) std::memcpy(values.data(), bytes_.data() + at_, static_cast<std::size_t>(n) * sizeof(T));
    at_ += static_cast<std::size_t>(n) * sizeof(T);
    return values;
  }
  std::vector<Vec3> get_points() {
    const std::uint64_t n = get<std::uint64_t>();
    if (n > (bytes_.size() - at_) / (3 * sizeof(double))) throw BlockJobError("block result truncated (an array runs past its end)");
    std::vector<Vec3> points(static_cast<std::size_t>(n));
    for (Vec3& p : points) {
      const double x = get<double>(), y = get<double>(), z = get<double>();
      p = Vec3(x, y, z);
    }
    return points;
  }
  bool at_end() const { return at_ == bytes_.size(); }

 private:
  void need(std::size_t n) const {
    if (bytes_.size() - at_ < n) throw BlockJobError("block result truncated");
  }
  const std::string& bytes_;
  std::size_t at_ = 0;
};

// The statistics a block's result carries: what finish_blocks and the report add up. Not its
// times: the same job gives the same bytes.
void put_stats(Writer& w, const RubStats& s) {
  w.put<std::uint64_t>(s.insertions);
  w.put<std::uint64_t>(s.rejected_points);
  w.put<std::uint64_t>(s.front_edges_processed);
  w.put<std::uint64_t>(s.seeds);
  w.put<std::uint64_t>(s.scaffold_points);
  w.put<std::uint8_t>(s.scaffold_dropped ? 1 : 0);
  w.put<std::uint64_t>(s.halo_insertions);
  w.put<std::uint64_t>(s.wide_blocks);
  w.put<std::uint64_t>(s.repaired_blocks);
}

RubStats get_stats(Reader& r) {
  RubStats s;
  s.insertions = r.get<std::uint64_t>();
  s.rejected_points = r.get<std::uint64_t>();
  s.front_edges_processed = r.get<std::uint64_t>();
  s.seeds = r.get<std::uint64_t>();
  s.scaffold_points = r.get<std::uint64_t>();
  s.scaffold_dropped = r.get<std::uint8_t>() != 0;
  s.halo_insertions = r.get<std::uint64_t>();
  s.wide_blocks = r.get<std::uint64_t>();
  s.repaired_blocks = r.get<std::uint64_t>();
  return s;
}

std::string encode(const BlockSamples& bl, std::uint64_t fingerprint, std::size_t block, std::size_t blocks) {
  Writer w;
  for (const char c : kMagic) w.put(c);
  w.put<std::uint64_t>(fingerprint);
  w.put<std::uint64_t>(block);
  w.put<std::uint64_t>(blocks);
  w.put_points(bl.pos);
  w.put_array(bl.cell);
  w.put_array(bl.shell);
  put_stats(w, bl.stats);
  w.put<std::uint64_t>(bl.cells);
  w.put_points(bl.overflow_points);
  w.put_array(bl.triangles);
  w.put(kEndMarker);
  return w.take();
}

// Block `block`'s result, checked against the fingerprint, the grid and the skin's shells and
// cells (a result whose references point past what exists never reaches the mesher).
BlockSamples decode(const std::string& bytes, std::uint64_t fingerprint, std::size_t block, const BlockLayout& layout,
                    const SkinModel& skin, const SkinTopology& topology) {
  Reader r(bytes);
  for (const char c : kMagic)
    if (r.get<char>() != c) throw BlockJobError("not a SkinMesh block result (or one of another format version)");
  if (r.get<std::uint64_t>() != fingerprint)
    throw BlockJobError("a block result made for another molecule, other mesher options or another block grid");
  const std::uint64_t b = r.get<std::uint64_t>(), n = r.get<std::uint64_t>();
  if (b != block || n != layout.size())
    throw BlockJobError("the result of block " + std::to_string(b) + " of " + std::to_string(n) + ", where block " +
                        std::to_string(block) + " of " + std::to_string(layout.size()) + " was expected");
  BlockSamples bl;
  bl.pos = r.get_points();
  bl.cell = r.get_array<CellId>();
  bl.shell = r.get_array<int>();
  bl.stats = get_stats(r);
  bl.cells = r.get<std::uint64_t>();
  bl.overflow_points = r.get_points();
  bl.triangles = r.get_array<std::array<rub::SampleRef, 3>>();
  if (r.get<std::uint64_t>() != kEndMarker || !r.at_end()) throw BlockJobError("block result damaged (no end marker where expected)");
  if (bl.cell.size() != bl.pos.size() || bl.shell.size() != bl.pos.size())
    throw BlockJobError("block result damaged (sample arrays of different lengths)");
  for (std::size_t i = 0; i < bl.pos.size(); ++i)
    if (bl.cell[i] < 0 || static_cast<std::size_t>(bl.cell[i]) >= skin.num_cells() || bl.shell[i] < 0 ||
        static_cast<std::size_t>(bl.shell[i]) >= topology.shells.size() || !bl.pos[i].allFinite())
      throw BlockJobError("block result damaged (sample " + std::to_string(i) + " out of range)");
  return bl;
}

}  // namespace

std::size_t BlockGrid::size() const { return numbering_of(*this).size(); }

int BlockGrid::colour(std::size_t block) const { return numbering_of(*this).color(block); }

std::vector<std::size_t> BlockGrid::of_colour(int colour) const { return numbering_of(*this).of_color(colour); }

BlockGrid plan_block_grid(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params) {
  rub::check_mesher_input(skin, params);
  const BlockLayout layout = rub::choose_blocks(skin, topology, params);
  if (layout.size() <= 1)
    throw std::invalid_argument(
        "the skin is meshed in one triangulation with these options (a small molecule, a block width below 0, or a "
        "kept triangulation): there are no blocks to run as jobs; give a block width to cut it");
  return {layout.cuts};
}

std::uint64_t block_job_fingerprint(const SkinModel& skin, const RubParameters& params, const BlockGrid& grid) {
  Fingerprint f;
  f.add(skin.parameters().probe);
  f.add(skin.parameters().shrink);
  f.add(static_cast<std::uint64_t>(skin.num_balls()));
  for (std::size_t i = 0; i < skin.num_balls(); ++i) {
    const Vec3 c = skin.ball_center(i);
    f.add(c.x());
    f.add(c.y());
    f.add(c.z());
    f.add(skin.ball_radius(i));
  }
  f.add(params.epsilon);
  f.add(params.gamma);
  f.add(params.placement_factor);
  f.add(static_cast<std::uint8_t>(params.scaffold));
  f.add(params.scaffold_clearance);
  f.add(static_cast<std::uint64_t>(params.max_insertions));
  for (const std::vector<double>& axis : grid.cuts) {
    f.add(static_cast<std::uint64_t>(axis.size()));
    for (const double x : axis) f.add(x);
  }
  return f.value();
}

std::vector<std::size_t> blocks_read_by(const BlockGrid& grid, std::size_t block) {
  const BlockLayout layout = numbering_of(grid);
  if (block >= layout.size()) throw std::invalid_argument("block " + std::to_string(block) + " of a grid of " + std::to_string(layout.size()));
  return rub::finished_neighbours(layout, block);
}

std::string run_block_job(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                          const BlockGrid& grid, std::size_t block,
                          const std::function<std::string(std::size_t)>& result_of) {
  rub::check_mesher_input(skin, params);
  const BlockLayout layout = layout_of(skin, grid);
  if (block >= layout.size())
    throw std::invalid_argument("block " + std::to_string(block) + " of a grid of " + std::to_string(layout.size()) + " blocks");
  const std::uint64_t fingerprint = block_job_fingerprint(skin, params, grid);
  std::vector<BlockSamples> blocks(layout.size());
  for (const std::size_t k : rub::finished_neighbours(layout, block))
    blocks[k] = decode(result_of(k), fingerprint, k, layout, skin, topology);
  std::optional<rub::ScaffoldPoints> scaffold;
  if (params.scaffold) scaffold = rub::scaffold_points(skin);
  const BlockSamples out =
      rub::sample_block_first(skin, topology, params, layout, block, scaffold ? &*scaffold : nullptr, blocks);
  return encode(out, fingerprint, block, layout.size());
}

RubResult merge_block_jobs(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                           const BlockGrid& grid, const std::function<std::string(std::size_t)>& result_of) {
  rub::check_mesher_input(skin, params);
  const BlockLayout layout = layout_of(skin, grid);
  const std::uint64_t fingerprint = block_job_fingerprint(skin, params, grid);
  std::vector<BlockSamples> blocks(layout.size());
  for (std::size_t k = 0; k < layout.size(); ++k) blocks[k] = decode(result_of(k), fingerprint, k, layout, skin, topology);
  const std::size_t bad = rub::block_with_bad_triangle(layout, blocks);
  if (bad < blocks.size())
    throw BlockJobError("the result of block " + std::to_string(bad) + " is damaged (a triangle corner that is no sample)");
  return rub::mesh_or_fall_back(skin, topology, params, layout, [&](RubStats& stats) {
    std::optional<rub::ScaffoldPoints> scaffold;
    if (params.scaffold) scaffold = rub::scaffold_points(skin);
    return rub::finish_blocks(skin, topology, params, layout, scaffold, blocks, stats);
  });
}

}  // namespace skinmesh::surface
