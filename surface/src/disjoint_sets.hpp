// Union-find over integer ids (int ids halve its memory against size_t), for the mesh's
// connected pieces and vertex links and the alpha complex's components.
#pragma once

#include <cstddef>
#include <numeric>
#include <vector>

namespace skinmesh::surface {

class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n = 0) { reset(n); }
  void reset(std::size_t n) {
    parent_.resize(n);
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  std::size_t size() const { return parent_.size(); }
  std::size_t find(std::size_t i) {
    while (parent_[i] != static_cast<int>(i)) i = parent_[i] = parent_[parent_[i]];  // path halving
    return i;
  }
  void unite(std::size_t a, std::size_t b) { parent_[find(a)] = static_cast<int>(find(b)); }

 private:
  std::vector<int> parent_;
};

}  // namespace skinmesh::surface
