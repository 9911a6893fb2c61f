#include "sizing.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <boost/iterator/counting_iterator.hpp>

#include <algorithm>
#include <limits>

namespace skinmesh::volume::detail {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

// Vertices searched per query for the min of h_v + grading |x - v|.
constexpr unsigned kNeighbours = 4;

// Index -> point, so the tree stores indices and the search returns them.
struct IndexPointMap {
  using key_type = std::size_t;
  using value_type = Point;
  using reference = const Point&;
  using category = boost::readable_property_map_tag;
  const std::vector<Point>* points = nullptr;
  friend reference get(const IndexPointMap& map, key_type i) { return (*map.points)[i]; }
};

using Traits = CGAL::Search_traits_adapter<std::size_t, IndexPointMap, CGAL::Search_traits_3<Kernel>>;
using Search = CGAL::Orthogonal_k_neighbor_search<Traits>;

}  // namespace

struct SizingField::Tree {
  std::vector<Point> points;
  IndexPointMap map;
  Search::Tree tree;
  Search::Distance distance;
  explicit Tree(const std::vector<Vec3>& vertices)
      : points(make_points(vertices)),
        map{&points},
        tree(boost::counting_iterator<std::size_t>(0),
             boost::counting_iterator<std::size_t>(points.size()), Search::Tree::Splitter(),
             Traits(map)),
        distance(map) {
    tree.build();  // now, so queries are read-only
  }
  static std::vector<Point> make_points(const std::vector<Vec3>& vertices) {
    std::vector<Point> p;
    p.reserve(vertices.size());
    for (const Vec3& v : vertices) p.emplace_back(v.x(), v.y(), v.z());
    return p;
  }
};

SizingField::SizingField(std::vector<Vec3> surface_points, std::vector<double> surface_size,
                         double grading, double max_edge)
    : points_(std::move(surface_points)),
      size_(std::move(surface_size)),
      grading_(grading),
      max_edge_(max_edge),
      tree_(std::make_unique<Tree>(points_)) {
  smallest_ = size_.empty() ? 0.0 : *std::min_element(size_.begin(), size_.end());
}

SizingField::~SizingField() = default;

double SizingField::operator()(const Vec3& x) const {
  const Search search(tree_->tree, Point(x.x(), x.y(), x.z()), kNeighbours, 0.0, true,
                      tree_->distance);
  double h = std::numeric_limits<double>::infinity();
  for (const auto& [index, squared_distance] : search) {
    h = std::min(h, size_[index] + grading_ * std::sqrt(squared_distance));
  }
  if (max_edge_ > 0.0) h = std::min(h, max_edge_);
  return h;
}

std::vector<Vec3> SizingField::octree_samples(const Vec3& lo, const Vec3& hi) const {
  std::vector<Vec3> samples;
  const double half = 0.5 * (hi - lo).maxCoeff();
  struct Cell {
    Vec3 centre;
    double half;
  };
  std::vector<Cell> stack{{0.5 * (lo + hi), half}};
  // Never below the surface's own size: the surface vertices sample the field there.
  const double smallest_half = 0.5 * smallest_;
  while (!stack.empty()) {
    const Cell cell = stack.back();
    stack.pop_back();
    if (2.0 * cell.half > 2.0 * (*this)(cell.centre) && cell.half > smallest_half) {
      const double q = 0.5 * cell.half;
      for (int k = 0; k < 8; ++k) {
        const Vec3 offset((k & 1) ? q : -q, (k & 2) ? q : -q, (k & 4) ? q : -q);
        stack.push_back({cell.centre + offset, q});
      }
    } else {
      samples.push_back(cell.centre);
    }
  }
  return samples;
}

}  // namespace skinmesh::volume::detail
