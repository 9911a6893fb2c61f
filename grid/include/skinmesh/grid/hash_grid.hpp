// A uniform spatial hash grid: cubic cells of width h keyed by their integer coordinates, each
// holding indices into the caller's arrays (the grid keeps no points and no distances).
// insert puts an index in the cells that meet a box around a point; visit walks the indices of
// the cells that meet a box around a query point, and the caller tests the actual distances.
//
// Points are anything with p[0], p[1], p[2] (Eigen vectors, std::array). The cell coordinates
// are folded into 21 bits an axis for the key, so cells 2^21 apart share a list: still correct
// (the caller measures), only slower, and far beyond a molecule's extent in cells.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <tsl/robin_map.h>

namespace skinmesh::grid {

class HashGrid {
 public:
  explicit HashGrid(double h = 1.0) : h_(h) {}

  // Empties the grid and sets the cell width.
  void reset(double h) {
    h_ = h;
    head_.clear();
    entries_.clear();
  }
  double cell_width() const { return h_; }
  bool empty() const { return entries_.empty(); }
  // Entries (an index inserted in k cells counts k times).
  std::size_t size() const { return entries_.size(); }
  // Room for n insertions (the cells grow as they come: their number is not known).
  void reserve(std::size_t n) { entries_.reserve(n); }

  // Puts index in every cell that meets the box of half-width reach around p (0: p's cell).
  template <class P>
  void insert(int index, const P& p, double reach = 0.0) {
    std::int64_t lo[3], hi[3];
    cell_range(p, reach, lo, hi);
    for (std::int64_t i = lo[0]; i <= hi[0]; ++i)
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
        for (std::int64_t k = lo[2]; k <= hi[2]; ++k) {
          const int entry = static_cast<int>(entries_.size());
          const auto [it, fresh] = head_.try_emplace(key(i, j, k), entry);
          entries_.push_back({index, fresh ? -1 : it->second});
          it.value() = entry;
        }
  }

  // Calls visit(index) for the indices in every cell that meets the box of half-width reach
  // around p (0: p's cell) until it returns true; returns whether it did. Cells are walked
  // with x outermost and z innermost, and in a cell the index inserted last comes first, so
  // the order is fixed by the insertions alone.
  template <class P, class Visit>
  bool visit(const P& p, double reach, Visit&& visit) const {
    std::int64_t lo[3], hi[3];
    cell_range(p, reach, lo, hi);
    for (std::int64_t i = lo[0]; i <= hi[0]; ++i)
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
        for (std::int64_t k = lo[2]; k <= hi[2]; ++k) {
          const auto it = head_.find(key(i, j, k));
          if (it == head_.end()) continue;
          for (int e = it->second; e >= 0; e = entries_[static_cast<std::size_t>(e)].next)
            if (visit(entries_[static_cast<std::size_t>(e)].index)) return true;
        }
    return false;
  }

  // Integer cell coordinate of x along one axis; clamped (NaN to the low end) so that absurd
  // coordinates cannot overflow the conversion.
  std::int64_t cell_coordinate(double x) const {
    const double q = std::floor(x / h_);
    return static_cast<std::int64_t>(q > -1e15 ? (q < 1e15 ? q : 1e15) : -1e15);
  }

 private:
  struct Entry {
    int index;
    int next;  // next entry of the same cell, -1 at the end
  };
  // splitmix64 finaliser: neighbouring cells have keys that differ in a few low bits, which a
  // weak mix turns into long probe runs.
  struct KeyHash {
    std::size_t operator()(std::uint64_t x) const noexcept {
      x ^= x >> 30;
      x *= 0xBF58476D1CE4E5B9ull;
      x ^= x >> 27;
      x *= 0x94D049BB133111EBull;
      x ^= x >> 31;
      return static_cast<std::size_t>(x);
    }
  };
  static std::uint64_t key(std::int64_t i, std::int64_t j, std::int64_t k) {
    auto q = [](std::int64_t c) { return static_cast<std::uint64_t>(c + (1 << 20)) & 0x1fffff; };
    return (q(i) << 42) | (q(j) << 21) | q(k);
  }
  template <class P>
  void cell_range(const P& p, double reach, std::int64_t lo[3], std::int64_t hi[3]) const {
    for (int a = 0; a < 3; ++a) {
      lo[a] = cell_coordinate(p[a] - reach);
      hi[a] = cell_coordinate(p[a] + reach);
    }
  }

  double h_;
  tsl::robin_map<std::uint64_t, int, KeyHash> head_;  // cell key -> its last entry
  std::vector<Entry> entries_;
};

}  // namespace skinmesh::grid
