// The backend table: one row per backend (its id, name, runner, whether it needs the surface
// mesher's retained triangulation, a one-line description). Names, parsing, the CLI's choices,
// `compare` and the benchmark all read it, so a new backend is one row here (and its enum
// value). Also the child process every backend runs in.
#include <cstdio>
#include <cstring>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "backends.hpp"
#include "skinmesh/volume/isolated_call.hpp"

namespace skinmesh::volume {

namespace detail {

namespace {

struct BackendRow {
  BackendInfo info;
  BackendRunner runner;
};

const BackendRow kBackends[] = {
    {{Backend::tetgen, "tetgen", false, true,
      "TetGen 1.5: constrained Delaunay refinement of the kept surface and outer boundary, then its optimizer"},
     run_tetgen},
    {{Backend::cgal, "cgal", false, true,
      "CGAL Mesh_3: Delaunay refinement keeping each surface triangle's empty sphere, then perturb and exude"},
     run_cgal},
    {{Backend::gmsh, "gmsh", false, true,
      "gmsh 4 HXT: parallel Delaunay refinement inside the kept discrete surfaces, then gmsh's optimizer"},
     run_gmsh},
    {{Backend::rub, "rub", true, false,
      "ours: Delaunay refinement of the surface mesher's retained triangulation, then sliver removal"},
     run_rub},
};

const BackendRow& row_of(Backend backend) {
  for (const BackendRow& row : kBackends) {
    if (row.info.id == backend) return row;
  }
  throw std::invalid_argument("backend id " + std::to_string(static_cast<int>(backend)) +
                              " is not in the backend table");
}

// --- the mesh and errors through the pipe: plain bytes, read back in the same order ---

constexpr char kMesh = 'M';
constexpr char kVolumeError = 'E';

class Writer {
 public:
  template <typename T>
  void put(const T& value) { bytes_.append(reinterpret_cast<const char*>(&value), sizeof value); }
  template <typename T>
  void put_array(const std::vector<T>& values) {
    put(values.size());
    bytes_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  }
  void put_string(const std::string& text) {
    put(text.size());
    bytes_ += text;
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  Reader(const std::string& bytes, std::size_t at) : bytes_(bytes), at_(at) {}
  template <typename T>
  T get() {
    T value;
    take(&value, sizeof value);
    return value;
  }
  template <typename T>
  std::vector<T> get_array() {
    const auto n = get<std::size_t>();
    if (n > (bytes_.size() - at_) / sizeof(T)) truncated();
    std::vector<T> values(n);
    take(values.data(), n * sizeof(T));
    return values;
  }
  std::string get_string() {
    const auto n = get<std::size_t>();
    if (n > bytes_.size() - at_) truncated();
    std::string text = bytes_.substr(at_, n);
    at_ += n;
    return text;
  }

 private:
  [[noreturn]] static void truncated() { throw VolumeError("the backend's result came back truncated"); }
  void take(void* out, std::size_t n) {
    if (n > bytes_.size() - at_) truncated();
    std::memcpy(out, bytes_.data() + at_, n);
    at_ += n;
  }
  const std::string& bytes_;
  std::size_t at_;
};

std::string pack(const RawMesh& mesh) {
  Writer w;
  w.bytes() += kMesh;
  w.put_array(mesh.points);
  w.put_array(mesh.tets);
  w.put_array(mesh.region);
  w.put_string(mesh.settings);
  w.put(mesh.warnings.size());
  for (const std::string& warning : mesh.warnings) w.put_string(warning);
  w.put(mesh.phases.size());
  for (const auto& [name, seconds] : mesh.phases) {
    w.put_string(name);
    w.put(seconds);
  }
  return std::move(w.bytes());
}

RawMesh unpack(const std::string& bytes) {
  Reader r(bytes, 1);
  RawMesh mesh;
  mesh.points = r.get_array<Vec3>();
  mesh.tets = r.get_array<std::array<int, 4>>();
  mesh.region = r.get_array<int>();
  mesh.settings = r.get_string();
  const auto warnings = r.get<std::size_t>();
  for (std::size_t i = 0; i < warnings; ++i) mesh.warnings.push_back(r.get_string());
  const auto phases = r.get<std::size_t>();
  for (std::size_t i = 0; i < phases; ++i) {
    std::string name = r.get_string();
    mesh.phases.emplace_back(std::move(name), r.get<double>());
  }
  return mesh;
}

std::string pack(const VolumeError& error) {
  Writer w;
  w.bytes() += kVolumeError;
  w.put_string(error.what());
  w.put_array(error.offending_triangles());
  return std::move(w.bytes());
}

[[noreturn]] void rethrow_volume_error(const std::string& bytes) {
  Reader r(bytes, 1);
  std::string message = r.get_string();
  throw VolumeError(message, r.get_array<int>());
}

// A crashed library says nothing; intersecting triangles are the usual cause, so name them.
[[noreturn]] void report_crash(const BackendRow& row, const Domain& domain, const IsolatedOutcome& outcome) {
  std::string message = std::string("the ") + row.info.name + " backend " + describe_failure(outcome);
  std::vector<int> offending;
  const auto pairs = find_self_intersections(domain);
  if (!pairs.empty()) {
    message += "; the domain has self-intersecting triangles (found by a separate check):";
    std::set<int> triangles;
    for (const auto& pair : pairs) triangles.insert(pair.begin(), pair.end());
    for (int t : triangles) {
      const int surface_index = domain.surface_triangle[t];
      message += (t == *triangles.begin() ? " " : ", ") +
                 (surface_index >= 0 ? "surface triangle " + std::to_string(surface_index)
                                     : "outer boundary triangle " + std::to_string(t - static_cast<int>(domain.outer_first)));
      if (surface_index >= 0) offending.push_back(surface_index);
    }
  }
  throw VolumeError(message + log_excerpt(outcome.log, row.info.name), offending);
}

}  // namespace

RawMesh run_backend(Backend backend, const Domain& domain, const surface::RubResult& rub,
                    const VolumeParameters& params) {
  const BackendRow& row = row_of(backend);
  if (row.info.needs_triangulation && rub.delaunay.tetrahedra.empty()) {
    throw VolumeError(std::string("the ") + row.info.name +
                      " backend needs the surface mesher's retained triangulation, and it is empty");
  }
  if (!row.info.isolated) return row.runner(domain, rub, params);
  const IsolatedOutcome outcome = run_isolated([&] {
    try {
      return pack(row.runner(domain, rub, params));
    } catch (const VolumeError& e) {
      return pack(e);  // with its offending triangles
    }
  });
  if (params.backend_log) std::fputs(outcome.log.c_str(), stderr);
  if (!outcome.finished && outcome.error.empty()) report_crash(row, domain, outcome);
  if (!outcome.finished || outcome.payload.empty()) {
    throw VolumeError(std::string("the ") + row.info.name + " backend " + describe_failure(outcome) +
                      log_excerpt(outcome.log, row.info.name));
  }
  if (outcome.payload[0] == kVolumeError) rethrow_volume_error(outcome.payload);
  RawMesh mesh = unpack(outcome.payload);
  for (const auto& tet : mesh.tets) {
    for (int v : tet) {
      if (v < 0 || static_cast<std::size_t>(v) >= mesh.points.size()) {
        throw VolumeError(std::string("the ") + row.info.name + " backend returned a tet with a bad vertex index");
      }
    }
  }
  if (!mesh.region.empty() && mesh.region.size() != mesh.tets.size()) {
    throw VolumeError(std::string("the ") + row.info.name + " backend returned region ids for some tets only");
  }
  return mesh;
}

std::string log_excerpt(const std::string& log, const std::string& prefix, std::size_t max_lines) {
  std::istringstream lines(log);
  std::string line, excerpt;
  std::size_t kept = 0;
  while (std::getline(lines, line) && kept < max_lines) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    excerpt += "\n  " + prefix + ": " + line;
    ++kept;
  }
  return excerpt;
}

}  // namespace detail

const std::vector<BackendInfo>& backends() {
  static const std::vector<BackendInfo> infos = [] {
    std::vector<BackendInfo> all;
    for (const detail::BackendRow& row : detail::kBackends) all.push_back(row.info);
    return all;
  }();
  return infos;
}

const BackendInfo& backend_info(Backend backend) {
  for (const BackendInfo& info : backends()) {
    if (info.id == backend) return info;
  }
  return detail::row_of(backend).info;  // throws: not in the table
}

const char* to_string(Backend backend) { return backend_info(backend).name; }

std::string backend_names(const std::string& separator) {
  std::string names;
  for (const BackendInfo& info : backends()) names += (names.empty() ? "" : separator) + info.name;
  return names;
}

Backend backend_from_string(const std::string& name) {
  for (const BackendInfo& info : backends()) {
    if (name == info.name) return info.id;
  }
  throw std::invalid_argument("unknown backend '" + name + "' (valid: " + backend_names() + ")");
}

}  // namespace skinmesh::volume
