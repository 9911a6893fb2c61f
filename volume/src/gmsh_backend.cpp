// gmsh backend (gmsh 4.8's C++ API, Debian's libgmsh-dev): the domain as discrete surfaces,
// one per kept shell and one for the outer boundary, each holding its triangles exactly as
// given (a discrete surface with a mesh is never re-meshed); one volume per part of the domain
// (body component, kept cavity, bulk solvent) bounded by the surfaces around it; HXT
// (Mesh.Algorithm3D 10: Delaunay refinement, then gmsh's optimizer) fills the volumes with the
// stage's sizing field as gmsh's size callback. gmsh throws std::string on an error (the API
// sets General.AbortOnError 2); that and every message it logged become the VolumeError. The
// stage runs this in a child process (backend_table.cpp), so a crash of gmsh is an error too.
#include <gmsh.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <unordered_map>
#include <vector>

#include "backends.hpp"

namespace skinmesh::volume::detail {

namespace {

constexpr int kTriangle = 2;     // gmsh element type: 3-node triangle
constexpr int kTetrahedron = 4;  // 4-node tetrahedron
constexpr int kHxt = 10;         // Mesh.Algorithm3D
// gmsh's messages quoted in an error.
constexpr std::size_t kMaxLogLines = 12;

// gmsh's state is global: initialize once per run, finalize however the run ends.
struct GmshSession {
  GmshSession() { gmsh::initialize(0, nullptr, false); }
  ~GmshSession() {
    try {
      gmsh::finalize();
    } catch (...) {
    }
  }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
};

std::string gmsh_log() {
  std::vector<std::string> lines;
  gmsh::logger::get(lines);
  std::string log;
  for (const std::string& line : lines) log += line + "\n";
  return log;
}

// What gmsh said, kept to its warnings and errors when there are any.
std::string gmsh_messages() {
  const std::string log = gmsh_log();
  std::string problems;
  std::size_t start = 0;
  while (start < log.size()) {
    const std::size_t end = log.find('\n', start);
    const std::string line = log.substr(start, end - start);
    if (line.rfind("Error", 0) == 0 || line.rfind("Warning", 0) == 0) problems += line + "\n";
    start = end == std::string::npos ? log.size() : end + 1;
  }
  return log_excerpt(problems.empty() ? log : problems, "gmsh", kMaxLogLines);
}

// One discrete surface per kept shell, in shell order, then the outer boundary.
struct Surfaces {
  std::vector<int> group_of_triangle;
  std::vector<std::vector<int>> triangles;  // domain triangle indices per group
  std::vector<int> tag;                     // gmsh tag per group
};

Surfaces group_triangles(const Domain& domain) {
  Surfaces s;
  std::unordered_map<int, int> group_of_shell;
  s.group_of_triangle.resize(domain.triangles.size());
  for (std::size_t t = 0; t < domain.triangles.size(); ++t) {
    const auto [it, added] = group_of_shell.emplace(domain.triangle_shell[t], static_cast<int>(s.triangles.size()));
    if (added) s.triangles.emplace_back();
    s.group_of_triangle[t] = it->second;
    s.triangles[it->second].push_back(static_cast<int>(t));
  }
  return s;
}

// Adds the surfaces' nodes (tag = domain point index + 1) and triangles.
void add_surfaces(const Domain& domain, Surfaces& s) {
  std::vector<int> group_of_point(domain.points.size(), -1);
  for (std::size_t g = 0; g < s.triangles.size(); ++g) {
    const int tag = gmsh::model::addDiscreteEntity(2);
    s.tag.push_back(tag);
    std::vector<std::size_t> node_tags, triangle_nodes;
    std::vector<double> coordinates;
    for (int t : s.triangles[g]) {
      for (int v : domain.triangles[t]) {
        triangle_nodes.push_back(static_cast<std::size_t>(v) + 1);
        if (group_of_point[v] == static_cast<int>(g)) continue;
        if (group_of_point[v] >= 0) {
          throw VolumeError("gmsh: two surfaces of the domain share point " + std::to_string(v) +
                            " (shells touch)");
        }
        group_of_point[v] = static_cast<int>(g);
        node_tags.push_back(static_cast<std::size_t>(v) + 1);
        for (int k = 0; k < 3; ++k) coordinates.push_back(domain.points[v][k]);
      }
    }
    gmsh::model::mesh::addNodes(2, tag, node_tags, coordinates);
    gmsh::model::mesh::addElementsByType(tag, kTriangle, {}, triangle_nodes);
  }
  for (std::size_t v = 0; v < domain.points.size(); ++v) {
    if (group_of_point[v] < 0) throw VolumeError("gmsh: domain point " + std::to_string(v) + " is on no triangle");
  }
}

double bounding_diagonal(const Domain& domain, const std::vector<int>& triangles) {
  Vec3 lo = domain.points[domain.triangles[triangles[0]][0]], hi = lo;
  for (int t : triangles) {
    for (int v : domain.triangles[t]) {
      lo = lo.cwiseMin(domain.points[v]);
      hi = hi.cwiseMax(domain.points[v]);
    }
  }
  return (hi - lo).norm();
}

// One volume per part, bounded by the surfaces on its sides; the enclosing surface (the one
// with the largest bounding box, each shell being closed) first, as gmsh wants the exterior
// loop first. Returns the volume tags, indexed by part.
std::vector<int> add_volumes(const Domain& domain, const Surfaces& s) {
  const std::size_t parts = domain.part_region.size();
  std::vector<std::vector<int>> groups_of_part(parts);
  for (std::size_t g = 0; g < s.triangles.size(); ++g) {
    const int t = s.triangles[g].front();  // every triangle of a shell has the same sides
    for (int part : {domain.back_part[t], domain.front_part[t]}) {
      if (part >= 0) groups_of_part[part].push_back(static_cast<int>(g));
    }
  }
  std::vector<int> volume_tag(parts, -1);
  for (std::size_t part = 0; part < parts; ++part) {
    std::vector<int>& groups = groups_of_part[part];
    if (groups.empty()) throw VolumeError("gmsh: a part of the domain has no bounding surface");
    std::vector<double> size;
    for (int g : groups) size.push_back(bounding_diagonal(domain, s.triangles[g]));
    const auto outer = std::max_element(size.begin(), size.end()) - size.begin();
    std::swap(groups[0], groups[outer]);
    std::vector<int> loops;
    for (int g : groups) loops.push_back(gmsh::model::geo::addSurfaceLoop({s.tag[g]}));
    volume_tag[part] = gmsh::model::geo::addVolume(loops);
  }
  gmsh::model::geo::synchronize();
  return volume_tag;
}

void set_options(const VolumeParameters& params) {
  gmsh::option::setNumber("Mesh.Algorithm3D", kHxt);
  gmsh::option::setNumber("Mesh.Optimize", params.gmsh_optimize_threshold > 0.0 ? 1 : 0);
  gmsh::option::setNumber("Mesh.OptimizeThreshold", params.gmsh_optimize_threshold);
  gmsh::option::setNumber("General.NumThreads", params.gmsh_threads);
  // The sizes are the stage's sizing field alone (the size callback), not the boundary
  // mesh's sizes interpolated inwards, so that every backend grades the same way.
  gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
  gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
  // Keep our node tags (domain point + 1): renumbering after meshing would permute them.
  gmsh::option::setNumber("Mesh.Renumber", 0);
}

std::string settings_text(const VolumeParameters& params) {
  std::string version;
  gmsh::option::getString("General.Version", version);
  return "gmsh " + version + " HXT (Mesh.Algorithm3D 10), Mesh.Optimize " +
         std::string(params.gmsh_optimize_threshold > 0.0 ? "1" : "0") + ", Mesh.OptimizeThreshold " +
         format_number(params.gmsh_optimize_threshold) + ", General.NumThreads " +
         std::to_string(params.gmsh_threads) + ", sizes from the stage's sizing field";
}

// gmsh's nodes and tets as a RawMesh: the domain's points first (checked unmoved), new points
// after in gmsh's tag order; no new point may lie on a surface.
RawMesh read_mesh(const Domain& domain, const std::vector<int>& volume_tag) {
  RawMesh mesh;
  std::vector<std::size_t> tags;
  std::vector<double> coordinates, parametric;
  gmsh::model::mesh::getNodes(tags, coordinates, parametric, 2, -1, false, false);
  if (tags.size() != domain.points.size()) {
    throw VolumeError("gmsh changed the kept surfaces: " + std::to_string(tags.size()) + " nodes on them, " +
                      std::to_string(domain.points.size()) + " given (points added on the surface)");
  }
  gmsh::model::mesh::getNodes(tags, coordinates, parametric, -1, -1, false, false);
  std::vector<std::size_t> order(tags.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return tags[a] < tags[b]; });
  std::unordered_map<std::size_t, int> index_of_tag;
  index_of_tag.reserve(tags.size());
  mesh.points.assign(domain.points.begin(), domain.points.end());
  std::size_t moved = 0, seen = 0;
  for (std::size_t i : order) {
    const Vec3 p(coordinates[3 * i], coordinates[3 * i + 1], coordinates[3 * i + 2]);
    if (tags[i] >= 1 && tags[i] <= domain.points.size()) {
      const int v = static_cast<int>(tags[i] - 1);
      moved += p != domain.points[v];
      ++seen;
      index_of_tag[tags[i]] = v;
    } else {
      index_of_tag[tags[i]] = static_cast<int>(mesh.points.size());
      mesh.points.push_back(p);
    }
  }
  if (seen != domain.points.size() || moved > 0) {
    throw VolumeError("gmsh did not keep the domain's points: " + std::to_string(domain.points.size() - seen) +
                      " missing, " + std::to_string(moved) + " moved");
  }
  for (std::size_t part = 0; part < volume_tag.size(); ++part) {
    std::vector<std::size_t> element_tags, node_tags;
    gmsh::model::mesh::getElementsByType(kTetrahedron, element_tags, node_tags, volume_tag[part]);
    for (std::size_t e = 0; e < element_tags.size(); ++e) {
      std::array<int, 4> tet;
      for (int k = 0; k < 4; ++k) {
        const auto found = index_of_tag.find(node_tags[4 * e + k]);
        if (found == index_of_tag.end()) throw VolumeError("gmsh returned a tet with an unknown node");
        tet[k] = found->second;
      }
      mesh.tets.push_back(tet);
      mesh.region.push_back(domain.part_region[part]);
    }
  }
  if (mesh.tets.empty()) throw VolumeError("gmsh returned no tetrahedra");
  return mesh;
}

}  // namespace

RawMesh run_gmsh(const Domain& domain, const surface::RubResult&, const VolumeParameters& params) {
  std::vector<std::pair<std::string, double>> phases;
  auto start = std::chrono::steady_clock::now();
  GmshSession session;
  try {
    gmsh::option::setNumber("General.Terminal", params.backend_log ? 1 : 0);
    gmsh::logger::start();
    gmsh::model::add("skinmesh");
    Surfaces surfaces = group_triangles(domain);
    add_surfaces(domain, surfaces);
    const std::vector<int> volume_tag = add_volumes(domain, surfaces);
    set_options(params);
    const SizingField& sizing = *domain.sizing;
    gmsh::model::mesh::setSizeCallback(
        [&sizing](int, int, double x, double y, double z) { return sizing(Vec3(x, y, z)); });
    phases.emplace_back("model", seconds_since(start));
    start = std::chrono::steady_clock::now();
    gmsh::model::mesh::generate(3);
    phases.emplace_back("gmsh generate (HXT and optimizer)", seconds_since(start));
    start = std::chrono::steady_clock::now();
    RawMesh mesh = read_mesh(domain, volume_tag);
    phases.emplace_back("read back", seconds_since(start));
    mesh.phases = std::move(phases);
    mesh.settings = settings_text(params);
    return mesh;
  } catch (const std::string& error) {
    // gmsh's own exception: its last error, with what it logged before.
    throw VolumeError("gmsh failed: " + error + gmsh_messages());
  } catch (const VolumeError& e) {
    throw VolumeError(e.what() + gmsh_messages(), e.offending_triangles());
  }
}

}  // namespace skinmesh::volume::detail
