// TetGen backend: the domain as a piecewise-linear complex (one facet per triangle, a region
// point per region, a target size per point), tetrahedralized with
//   -p (PLC)  -Y (keep the boundary triangles: no Steiner points on them)  -A (regions)
//   -m (sizes at the input points, interpolated for new points: the grading)
//   -q<radius-edge>/<min dihedral>  -a<max volume>  -o/<max dihedral> (optimizer's bound)
//   -z (0-based)  -Q (quiet)
// in a forked child process: on bad input TetGen 1.5 throws after freeing its memory, and
// the double free kills the process before any catch (backend-pitfalls.md).
#define TETLIBRARY
#include <tetgen.h>

#include <cstdio>
#include <cstring>
#include <regex>
#include <stdexcept>
#include <set>
#include <string>

#include "backends.hpp"
#include "skinmesh/volume/isolated_call.hpp"

namespace skinmesh::volume::detail {

namespace {

std::string tetgen_switches(const VolumeParameters& params) {
  std::string switches = "pzQAm";
  if (!params.allow_surface_steiner) switches += "Y";
  switches += "q" + format_number(params.radius_edge);
  if (params.min_dihedral > 0.0) switches += "/" + format_number(params.min_dihedral);
  if (params.max_volume > 0.0) switches += "a" + format_number(params.max_volume);
  if (params.tetgen_max_dihedral > 0.0) switches += "o/" + format_number(params.tetgen_max_dihedral);
  switches += params.tetgen_switches;
  return switches;
}

// Fills `in` with the domain. tetgenio frees its arrays with delete[], so they are made
// with new[] here.
void fill_input(const Domain& domain, tetgenio& in) {
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(domain.points.size());
  in.pointlist = new REAL[3 * domain.points.size()];
  for (std::size_t i = 0; i < domain.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) in.pointlist[3 * i + k] = domain.points[i][k];
  }
  in.numberofpointmtrs = 1;
  in.pointmtrlist = new REAL[domain.points.size()];
  for (std::size_t i = 0; i < domain.points.size(); ++i) in.pointmtrlist[i] = domain.point_size[i];

  const std::size_t n_facets = domain.triangles.size();
  in.numberoffacets = static_cast<int>(n_facets);
  in.facetlist = new tetgenio::facet[n_facets];
  in.facetmarkerlist = new int[n_facets];
  for (std::size_t f = 0; f < n_facets; ++f) {
    tetgenio::facet& facet = in.facetlist[f];
    tetgenio::init(&facet);
    facet.numberofpolygons = 1;
    facet.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&facet.polygonlist[0]);
    facet.polygonlist[0].numberofvertices = 3;
    facet.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k) facet.polygonlist[0].vertexlist[k] = domain.triangles[f][k];
    // Marker = triangle index + 1, so TetGen's complaints ("facet #m") name the triangle.
    in.facetmarkerlist[f] = static_cast<int>(f) + 1;
  }

  in.numberofregions = static_cast<int>(domain.seeds.size());
  in.regionlist = new REAL[5 * domain.seeds.size()];
  for (std::size_t r = 0; r < domain.seeds.size(); ++r) {
    for (int k = 0; k < 3; ++k) in.regionlist[5 * r + k] = domain.seeds[r].point[k];
    in.regionlist[5 * r + 3] = domain.seeds[r].region;
    in.regionlist[5 * r + 4] = -1.0;  // no per-region volume bound (the global -a applies)
  }
}

template <typename T>
void append_array(std::string& out, const T* data, std::size_t count) {
  out.append(reinterpret_cast<const char*>(data), count * sizeof(T));
}

template <typename T>
void read_array(const std::string& in, std::size_t& at, T* data, std::size_t count) {
  const std::size_t bytes = count * sizeof(T);
  if (at + bytes > in.size()) throw VolumeError("TetGen's result came back truncated");
  std::memcpy(data, in.data() + at, bytes);
  at += bytes;
}

// Where the background mesh samples the sizing field: the domain's points (at their own
// sizes) and the leaves of an octree over the domain's bounding box.
struct SizingSamples {
  std::vector<Vec3> points;
  std::vector<double> size;
};

SizingSamples sizing_samples(const Domain& domain) {
  SizingSamples samples{domain.points, domain.point_size};
  Vec3 lo = domain.points[domain.surface_points], hi = lo;
  for (std::size_t i = domain.surface_points; i < domain.points.size(); ++i) {
    lo = lo.cwiseMin(domain.points[i]);
    hi = hi.cwiseMax(domain.points[i]);
  }
  for (const Vec3& p : domain.sizing->octree_samples(lo, hi)) {
    samples.points.push_back(p);
    samples.size.push_back((*domain.sizing)(p));
  }
  return samples;
}

// TetGen's -m takes sizes from a background tet mesh when given one, interpolating linearly
// in its tets; sizes at the input points alone would be interpolated over the big first
// tets, leaving the molecule's interior at the surface size. The background mesh is the
// Delaunay tetrahedralization of the samples, made by TetGen itself so its format is right.
void make_background_mesh(const SizingSamples& samples, tetgenio& background) {
  tetgenio points;
  points.firstnumber = 0;
  points.numberofpoints = static_cast<int>(samples.points.size());
  points.pointlist = new REAL[3 * samples.points.size()];
  for (std::size_t i = 0; i < samples.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) points.pointlist[3 * i + k] = samples.points[i][k];
  }
  char switches[] = "zQ";
  tetrahedralize(switches, &points, &background);
  if (background.numberofpoints != points.numberofpoints) {
    throw std::runtime_error("TetGen changed the background mesh's points");
  }
  background.numberofpointmtrs = 1;
  background.pointmtrlist = new REAL[samples.size.size()];
  for (std::size_t i = 0; i < samples.size.size(); ++i) background.pointmtrlist[i] = samples.size[i];
}

// Runs in the child: tetrahedralize and pack points, tets and region attributes.
std::string tetrahedralize_packed(const Domain& domain, const SizingSamples& samples,
                                  const std::string& switches) {
  tetgenio in, out, background;
  fill_input(domain, in);
  make_background_mesh(samples, background);
  std::string buffer(switches);
  tetrahedralize(buffer.data(), &in, &out, nullptr, &background);
  if (out.numberofcorners != 4) throw std::runtime_error("TetGen returned non-linear tets");
  const std::size_t counts[3] = {static_cast<std::size_t>(out.numberofpoints),
                                 static_cast<std::size_t>(out.numberoftetrahedra),
                                 static_cast<std::size_t>(out.numberoftetrahedronattributes)};
  std::string packed;
  append_array(packed, counts, 3);
  append_array(packed, out.pointlist, 3 * counts[0]);
  append_array(packed, out.tetrahedronlist, 4 * counts[1]);
  if (counts[2] > 0) append_array(packed, out.tetrahedronattributelist, counts[1] * counts[2]);
  return packed;
}

RawMesh unpack(const std::string& packed) {
  std::size_t at = 0;
  std::size_t counts[3];
  read_array(packed, at, counts, 3);
  RawMesh mesh;
  std::vector<double> coordinates(3 * counts[0]);
  read_array(packed, at, coordinates.data(), coordinates.size());
  mesh.points.resize(counts[0]);
  for (std::size_t i = 0; i < counts[0]; ++i) {
    mesh.points[i] = Vec3(coordinates[3 * i], coordinates[3 * i + 1], coordinates[3 * i + 2]);
  }
  mesh.tets.resize(counts[1]);
  read_array(packed, at, mesh.tets.data(), mesh.tets.size());
  if (counts[2] > 0) {
    std::vector<double> attributes(counts[1] * counts[2]);
    read_array(packed, at, attributes.data(), attributes.size());
    mesh.region.resize(counts[1]);
    for (std::size_t t = 0; t < counts[1]; ++t) {
      mesh.region[t] = static_cast<int>(attributes[t * counts[2]]);
    }
  }
  for (const auto& tet : mesh.tets) {
    for (int v : tet) {
      if (v < 0 || static_cast<std::size_t>(v) >= counts[0]) {
        throw VolumeError("TetGen returned a tet with a bad vertex index");
      }
    }
  }
  return mesh;
}

// Facet markers TetGen names in its log ("[12, 40, 41] #1234"), as domain triangle indices.
std::set<int> named_facets(const std::string& log, std::size_t n_triangles) {
  std::set<int> facets;
  static const std::regex marker(R"(#(\d+))");
  for (auto it = std::sregex_iterator(log.begin(), log.end(), marker); it != std::sregex_iterator();
       ++it) {
    const long value = std::stol((*it)[1].str());
    if (value >= 1 && static_cast<std::size_t>(value) <= n_triangles) {
      facets.insert(static_cast<int>(value - 1));
    }
  }
  return facets;
}

std::string describe_triangle(const Domain& domain, int t) {
  if (domain.surface_triangle[t] >= 0) {
    return "surface triangle " + std::to_string(domain.surface_triangle[t]);
  }
  return "outer boundary triangle " + std::to_string(t - static_cast<int>(domain.outer_first));
}

[[noreturn]] void report_failure(const Domain& domain, const IsolatedOutcome& outcome) {
  std::set<int> facets = named_facets(outcome.log, domain.triangles.size());
  std::string source = "named by TetGen";
  if (facets.empty()) {
    // TetGen died without naming facets: find intersecting triangles ourselves.
    for (const auto& pair : find_self_intersections(domain)) facets.insert(pair.begin(), pair.end());
    source = "self-intersecting, found by a separate check";
  }
  std::string message = "TetGen " + describe_failure(outcome);
  std::vector<int> offending;
  if (!facets.empty()) {
    message += "; offending triangles (" + source + "):";
    for (int t : facets) {
      message += (offending.empty() ? " " : ", ") + describe_triangle(domain, t);
      if (domain.surface_triangle[t] >= 0) offending.push_back(domain.surface_triangle[t]);
    }
  }
  message += log_excerpt(outcome.log, "tetgen");
  throw VolumeError(message, offending);
}

}  // namespace

RawMesh run_tetgen(const Domain& domain, const surface::RubResult&, const VolumeParameters& params) {
  const std::string switches = tetgen_switches(params);
  auto start = std::chrono::steady_clock::now();
  const SizingSamples samples = sizing_samples(domain);
  const double sampling = seconds_since(start);
  start = std::chrono::steady_clock::now();
  const IsolatedOutcome outcome =
      run_isolated([&] { return tetrahedralize_packed(domain, samples, switches); });
  if (params.backend_log) std::fputs(outcome.log.c_str(), stderr);
  if (!outcome.finished) report_failure(domain, outcome);
  RawMesh mesh = unpack(outcome.payload);
  mesh.phases = {{"sizing samples", sampling}, {"tetgen (background mesh and tetrahedralize)", seconds_since(start)}};
  mesh.settings = "tetgen -" + switches;
  if (mesh.points.size() < domain.points.size()) {
    throw VolumeError("TetGen dropped input points (" + std::to_string(mesh.points.size()) +
                      " returned, " + std::to_string(domain.points.size()) + " given)");
  }
  return mesh;
}

}  // namespace skinmesh::volume::detail
