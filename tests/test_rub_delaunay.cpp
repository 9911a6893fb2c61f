// RubDelaunay (surface/src/rub_state.hpp) splits CGAL's insertion step in two and reaches
// CGAL's internal small-hole and large-hole fills. These tests hold it against CGAL's public
// insertion: the same points in the same order must give the same triangulation, through both
// fills, and the zone it reports must be the one the public find_conflicts reports. The
// candidate triangles found all at once after a batch of insertions must be those found star by
// star.
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "rub_state.hpp"
#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/topology.hpp"

namespace {

using skinmesh::surface::rub::DT;
using skinmesh::surface::rub::Point;
using Tet = std::array<int, 4>;

// Inserts p the way insert_sample does, after checking the zone against the public
// find_conflicts; returns the new vertex and sets boundary_size to the zone's boundary size.
DT::Vertex_handle insert_split(DT& dt, const Point& p, int id, DT::Cell_handle hint, std::size_t& boundary_size) {
  DT::Locate_type lt;
  int li, lj;
  const DT::Cell_handle c = dt.locate(p, lt, li, lj, hint);
  EXPECT_NE(lt, DT::VERTEX);
  std::vector<DT::Facet> pub_boundary, pub_internal;
  std::vector<DT::Cell_handle> pub_cells;
  dt.find_conflicts(p, c, std::back_inserter(pub_boundary), std::back_inserter(pub_cells), std::back_inserter(pub_internal));
  std::vector<DT::Facet> boundary, internal;
  std::vector<DT::Cell_handle> cells;
  dt.find_conflict_zone(p, c, boundary, cells, internal);
  EXPECT_EQ(boundary.size(), pub_boundary.size());
  EXPECT_EQ(internal.size(), pub_internal.size());
  EXPECT_EQ(cells.size(), pub_cells.size());
  std::sort(cells.begin(), cells.end());
  std::sort(pub_cells.begin(), pub_cells.end());
  EXPECT_EQ(cells, pub_cells);
  const DT::Vertex_handle v = dt.fill_conflict_zone(p, boundary, cells);
  v->info() = id;
  boundary_size = boundary.size();
  return v;
}

// The finite tetrahedra as sorted point ids.
std::set<Tet> tetrahedra(const DT& dt) {
  std::set<Tet> out;
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    Tet t;
    for (int k = 0; k < 4; ++k) t[k] = c->vertex(k)->info();
    std::sort(t.begin(), t.end());
    out.insert(t);
  }
  return out;
}

// Builds the triangulation of pts twice: CGAL's insert, and the split step (after the first
// four points, which make it three-dimensional). Returns the largest boundary the split saw.
std::size_t compare_with_cgal(const std::vector<Point>& pts) {
  DT ref, split;
  DT::Cell_handle h_ref, h_split;
  std::size_t largest = 0;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
    DT::Vertex_handle v = ref.insert(pts[i], h_ref);
    v->info() = i;
    h_ref = v->cell();
    if (split.dimension() < 3) {
      v = split.insert(pts[i], h_split);
      v->info() = i;
    } else {
      std::size_t boundary_size = 0;
      v = insert_split(split, pts[i], i, h_split, boundary_size);
      largest = std::max(largest, boundary_size);
    }
    h_split = v->cell();
  }
  EXPECT_TRUE(split.is_valid(false));
  EXPECT_EQ(split.number_of_vertices(), ref.number_of_vertices());
  EXPECT_EQ(split.number_of_finite_cells(), ref.number_of_finite_cells());
  EXPECT_EQ(tetrahedra(split), tetrahedra(ref));
  return largest;
}

TEST(RubDelaunay, SmallHolesGiveCgalsTriangulation) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  std::vector<Point> pts;
  for (int i = 0; i < 3000; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  const std::size_t largest = compare_with_cgal(pts);
  EXPECT_LE(largest, 128u) << "random points should only make small holes";
}

TEST(RubDelaunay, LargeHoleGivesCgalsTriangulation) {
  // Points near a sphere, then its centre: the centre conflicts with nearly every cell, a hole
  // far beyond the small-hole limit of 128 boundary facets.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> jitter(-1e-3, 1e-3);
  std::vector<Point> pts;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z), phi = 2.39996322972865332 * i;
    pts.emplace_back(5.0 * r * std::cos(phi) + jitter(rng), 5.0 * r * std::sin(phi) + jitter(rng), 5.0 * z + jitter(rng));
  }
  pts.emplace_back(0.01, -0.02, 0.03);
  const std::size_t largest = compare_with_cgal(pts);
  EXPECT_GT(largest, 128u) << "the centre's hole must take the large-hole fill";
}

}  // namespace

namespace {

namespace rub = skinmesh::surface::rub;
using skinmesh::surface::Vec3;

// The candidate triangles of st (marked facets of samples) and its front edges.
std::pair<std::set<rub::TriKey>, std::set<rub::EdgeKey>> candidates_and_front(const rub::State& st) {
  std::set<rub::TriKey> tris;
  for (auto f = st.dt.finite_facets_begin(); f != st.dt.finite_facets_end(); ++f) {
    if (!rub::facet_marked(*f)) continue;
    int id[3], n = 0;
    for (int i = 0; i < 4; ++i)
      if (i != f->second) id[n++] = f->first->vertex(i)->info();
    tris.insert(rub::tri_key(id[0], id[1], id[2]));
  }
  std::set<rub::EdgeKey> front;
  for (const rub::TriKey& t : tris)
    for (const rub::EdgeKey e : {rub::edge_key(t[0], t[1]), rub::edge_key(t[1], t[2]), rub::edge_key(t[0], t[2])})
      if (rub::is_front_edge(st, e)) front.insert(e);
  return {tris, front};
}

}  // namespace

TEST(RubCandidates, AllAtOnceAreTheCandidatesFoundStarByStar) {
  // A chain of five overlapping atoms; its mesh's vertices, and the first half of them (an open
  // patch, with a front), inserted both ways.
  std::vector<Vec3> centers;
  for (int i = 0; i < 5; ++i) centers.emplace_back(1.5 * i, 0.3 * (i % 2), -0.2 * (i % 3));
  const skinmesh::surface::SkinModel skin(centers, std::vector<double>(5, 1.7));
  const auto topology = skinmesh::surface::compute_topology(skin);
  const skinmesh::surface::RubParameters params;
  const auto mesh = skinmesh::surface::rub_mesh(skin, topology, params).mesh;
  ASSERT_GT(mesh.vertices.size(), 500u);
  for (const std::size_t count : {mesh.vertices.size(), mesh.vertices.size() / 2}) {
    rub::State star_by_star(skin, params), at_once(skin, params);
    rub::start_triangulation(star_by_star, nullptr);
    rub::start_triangulation(at_once, nullptr);
    rub::DT::Cell_handle h1, h2;
    for (std::size_t i = 0; i < count; ++i) {
      const Vec3& x = mesh.vertices[i];
      const auto cell = skin.locate(x);
      star_by_star.current_shell = at_once.current_shell = mesh.vertex_shell[i];
      h1 = rub::insert_sample(star_by_star, x, cell, h1)->cell();
      h2 = rub::insert_sample_alone(at_once, x, cell, h2)->cell();
    }
    EXPECT_TRUE(candidates_and_front(at_once).first.empty());
    rub::extract_all_candidate_triangles(at_once);
    const auto expected = candidates_and_front(star_by_star), got = candidates_and_front(at_once);
    EXPECT_EQ(got.first, expected.first) << count << " samples";
    EXPECT_EQ(got.second, expected.second) << count << " samples";
    if (count == mesh.vertices.size()) {
      EXPECT_EQ(got.first.size(), mesh.triangles.size()) << "every sample in: the candidates are the mesh";
      EXPECT_TRUE(got.second.empty());
    } else {
      EXPECT_FALSE(got.second.empty()) << "half the samples leave a front";
    }
  }
}
