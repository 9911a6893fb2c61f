// --volume: the volume-backend table, then its checks.
//
// Per molecule, the RUB surface is meshed once, here in the parent (SkinModel, topology,
// rub_mesh; timed); then each backend meshes the domain around that surface in its own child,
// one after the other (never at the same time), with the same VolumeParameters: the defaults,
// only the backend differs. The volume stage runs each backend in a grandchild of its own
// (TetGen in one more); their peak memory is counted through RUSAGE_CHILDREN. The backends and
// their order are the stage's table (volume::backends()).
#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "bench/common.hpp"
#include "progress.hpp"
#include "skinmesh/volume/report_json.hpp"
#include "skinmesh/volume/volume.hpp"
#include "stopwatch.hpp"
#include "surface_pipeline.hpp"

namespace skinmesh::bench {

namespace {

using apps::Progress;
using apps::Stopwatch;

volume::Backend volume_backend(std::size_t k) { return volume::backends()[k].id; }
const char* volume_backend_name(std::size_t k) { return volume::backends()[k].name; }
std::size_t volume_backend_count() { return volume::backends().size(); }

// One TargetCheck, and one backend phase, in fixed-size form.
struct VolumeTarget {
  char name[24] = {};
  double target = 0, achieved = 0;  // achieved: the worst value in the mesh
  int met = 0;
  std::size_t violating_tets = 0, violating_at_surface = 0, violating_all_surface = 0;
};
struct VolumePhase {
  char name[64] = {};
  double seconds = 0;
};

struct VolumeChildResult {
  double seconds_domain = 0, seconds_backend = 0, seconds_checks = 0;
  double seconds_total = 0;  // wall time of mesh_volume()
  double peak_mb = 0, baseline_mb = 0;
  std::size_t tets = 0, vertices = 0;
  double min_dihedral = 0, max_dihedral = 0, radius_edge_max = 0;  // degrees, degrees, ratio
  std::size_t below_5 = 0, below_10 = 0, below_15 = 0, above_165 = 0, nonpositive = 0;
  int surface_exact = 0;
  std::size_t surface_triangles = 0, triangles_missing = 0, triangles_wrong_sides = 0;
  std::size_t extra_interface_faces = 0, surface_points_moved = 0, surface_steiner_points = 0;
  int target_count = 0, phase_count = 0;
  VolumeTarget targets[4];
  VolumePhase phases[8];
  char settings[240] = {};  // the backend's settings, e.g. TetGen's switches
};
using VolumeMeasurement = Measurement<VolumeChildResult>;

struct VolumeRow : RowMolecule {
  std::string surface_error;  // the surface could not be meshed
  double seconds_surface = 0;  // SkinModel + topology + rub_mesh, in the parent
  std::size_t surface_triangles = 0, surface_vertices = 0, shells = 0;
  std::vector<VolumeMeasurement> runs = std::vector<VolumeMeasurement>(volume_backend_count());  // per backend
};

// Peak RSS of this process or of its largest finished child (TetGen's), MB.
double peak_memory_with_children_mb() {
  rusage usage{};
  const double children =
      getrusage(RUSAGE_CHILDREN, &usage) == 0 ? static_cast<double>(usage.ru_maxrss) / 1024.0 : 0.0;
  return std::max(apps::peak_memory_mb(), children);
}

void mesh_volume_child(const surface::RubResult& rub,
                       const volume::VolumeParameters& params, VolumeChildResult& result) {
  Stopwatch clock;
  const volume::VolumeResult v = volume::mesh_volume(rub, params);
  result.seconds_total = clock.seconds();
  result.peak_mb = peak_memory_with_children_mb();
  result.seconds_domain = v.seconds_domain;
  result.seconds_backend = v.seconds_backend;
  result.seconds_checks = v.seconds_checks;
  const volume::QualityReport& q = v.quality;
  result.tets = q.tets;
  result.vertices = q.vertices;
  result.min_dihedral = q.min_dihedral.min;
  result.max_dihedral = q.max_dihedral.max;
  result.radius_edge_max = q.radius_edge.max;
  result.below_5 = q.dihedral_below_5;
  result.below_10 = q.dihedral_below_10;
  result.below_15 = q.dihedral_below_15;
  result.above_165 = q.dihedral_above_165;
  result.nonpositive = q.nonpositive_volumes;
  const volume::ConformityReport& c = v.conformity;
  result.surface_exact = c.surface_exact;
  result.surface_triangles = c.surface_triangles;
  result.triangles_missing = c.triangles_missing;
  result.triangles_wrong_sides = c.triangles_wrong_sides;
  result.extra_interface_faces = c.extra_interface_faces;
  result.surface_points_moved = c.surface_points_moved;
  result.surface_steiner_points = c.surface_steiner_points;
  for (const volume::TargetCheck& t : v.targets) {
    if (result.target_count == static_cast<int>(std::size(result.targets))) break;
    VolumeTarget& out = result.targets[result.target_count++];
    std::snprintf(out.name, sizeof out.name, "%s", t.name.c_str());
    out.target = t.target;
    out.achieved = t.achieved;
    out.met = t.met;
    out.violating_tets = t.violating_tets;
    out.violating_at_surface = t.violating_at_surface;
    out.violating_all_surface = t.violating_all_surface;
  }
  for (const auto& [name, seconds] : v.backend_phases) {
    if (result.phase_count == static_cast<int>(std::size(result.phases))) break;
    VolumePhase& out = result.phases[result.phase_count++];
    std::snprintf(out.name, sizeof out.name, "%s", name.c_str());
    out.seconds = seconds;
  }
  std::snprintf(result.settings, sizeof result.settings, "%s", v.backend_settings.c_str());
}

// Fastest run of each timing, the largest memory; the meshes are the same in every run.
void merge_volume(VolumeMeasurement& best, const VolumeMeasurement& next) {
  if (!both_succeeded(best, next)) return;
  VolumeChildResult& b = best.result;
  const VolumeChildResult& n = next.result;
  b.seconds_domain = std::min(b.seconds_domain, n.seconds_domain);
  b.seconds_backend = std::min(b.seconds_backend, n.seconds_backend);
  b.seconds_checks = std::min(b.seconds_checks, n.seconds_checks);
  b.seconds_total = std::min(b.seconds_total, n.seconds_total);
  b.peak_mb = std::max(b.peak_mb, n.peak_mb);
}

// Backend k over the first backend of the table (TetGen, the default) of one figure; NaN
// unless both runs finished.
template <class Figure>
double backend_ratio(const VolumeRow& row, std::size_t k, Figure figure) {
  const VolumeMeasurement &first = row.runs[0], &other = row.runs[k];
  if (first.status != VolumeMeasurement::Status::ok || other.status != VolumeMeasurement::Status::ok) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return static_cast<double>(figure(other.result)) / std::max(static_cast<double>(figure(first.result)), 1e-9);
}
double tets_ratio(const VolumeRow& row, std::size_t k) {
  return backend_ratio(row, k, [](const VolumeChildResult& r) { return r.tets; });
}
double backend_seconds_ratio(const VolumeRow& row, std::size_t k) {
  return backend_ratio(row, k, [](const VolumeChildResult& r) { return r.seconds_backend; });
}
double total_seconds_ratio(const VolumeRow& row, std::size_t k) {
  return backend_ratio(row, k, [](const VolumeChildResult& r) { return r.seconds_total; });
}


// Reads the molecule and meshes its surface in this process; false (with the row's error
// set) when either fails.
bool mesh_row_surface(const fs::path& path, const BenchOptions& options, Progress& progress, VolumeRow& row,
                      surface::RubResult& rub) {
  io::Molecule molecule;
  if (!read_row_molecule(path, row, molecule)) return false;
  progress.begin(row.name + ": surface (SkinModel, topology, RUB mesher)");
  try {
    apps::SkinSurface skin =
        apps::mesh_molecule_surface(molecule, surface::SkinParameters{options.probe, options.shrink}, options.rub);
    rub = std::move(skin.rub);
    row.seconds_surface = skin.seconds.total();
  } catch (const std::exception& e) {
    row.surface_error = e.what();
  }
  progress.end();
  // The model is gone: give its pages back, so the children do not start with them counted
  // in their resident set. The retained triangulation stays, for the backends that use it.
  malloc_trim(0);
  row.surface_triangles = rub.mesh.triangles.size();
  row.surface_vertices = rub.mesh.vertices.size();
  row.shells = rub.mesh.shells.size();
  return row.surface_error.empty();
}

void measure_volume_backend(const surface::RubResult& rub, std::size_t k,
                            const BenchOptions& options, Progress& progress, VolumeRow& row) {
  const volume::Backend backend = volume_backend(k);
  const bool cgal = backend == volume::Backend::cgal;
  VolumeMeasurement& m = row.runs[k];
  if (cgal) m.note = cgal_skip_reason(options, row);
  if (!m.note.empty()) return;
  volume::VolumeParameters params;
  params.backend = backend;
  progress.begin(row.name + ": volume, " + volume::to_string(backend));
  const ChildWork<VolumeChildResult> work = [&](VolumeChildResult& r, const Checkpoint&) {
    mesh_volume_child(rub, params, r);
  };
  // The time limit only for CGAL (--cgal-timeout); the backend's own process dies with the
  // child stopped by it (isolated_call.cpp).
  const volume::IsolationLimits limits{cgal ? options.cgal_timeout : 0U, options.memory_limit_mb};
  m = measure_repeated(work, options.repeat, limits, merge_volume);
  progress.end();
}

void print_volume_header() {
  std::printf("%-12s %6s %8s %7s | %-7s %9s %8s %10s %8s %6s | %6s %6s %6s %6s %6s %6s %6s | %5s | %s\n",
              "molecule", "atoms", "surf(s)", "tris", "backend", "tets", "verts", "backend(s)", "total(s)", "MB", "min",
              "max", "RE", "<5", "<10", "<15", ">165", "exact", "missed targets / notes");
}

// "radius_edge > 1.5: 162 tets (worst 2.205, 150 at the surface)" per missed target.
std::string missed_targets(const VolumeChildResult& r) {
  std::string text;
  for (int i = 0; i < r.target_count; ++i) {
    const VolumeTarget& t = r.targets[i];
    if (t.met) continue;
    const bool lower_bound = std::strcmp(t.name, "min_dihedral") == 0;
    char line[200];
    std::snprintf(line, sizeof line, "%s%s %s %g: %zu tets (worst %.4g, %zu at the surface)", text.empty() ? "" : "; ",
                  t.name, lower_bound ? "<" : ">", t.target, t.violating_tets, t.achieved, t.violating_at_surface);
    text += line;
  }
  return text.empty() ? "none" : text;
}

void print_volume_run(const VolumeRow& row, std::size_t k) {
  const VolumeMeasurement& m = row.runs[k];
  std::string c[14];
  for (std::string& s : c) s = "-";
  std::string notes;
  if (m.status == VolumeMeasurement::Status::ok) {
    const VolumeChildResult& r = m.result;
    c[0] = integer_text(r.tets);
    c[1] = integer_text(r.vertices);
    c[2] = decimal(r.seconds_backend, 2);
    c[3] = decimal(r.seconds_total, 2);
    c[4] = decimal(r.peak_mb, 0);
    c[5] = decimal(r.min_dihedral, 2);
    c[6] = decimal(r.max_dihedral, 2);
    c[7] = decimal(r.radius_edge_max, 3);
    c[8] = integer_text(r.below_5);
    c[9] = integer_text(r.below_10);
    c[10] = integer_text(r.below_15);
    c[11] = integer_text(r.above_165);
    c[12] = r.surface_exact ? "yes" : "NO";
    notes = missed_targets(r);
    if (!r.surface_exact) {
      notes += "; surface: " + integer_text(r.triangles_missing) + " missing, " +
               integer_text(r.triangles_wrong_sides) + " wrong sides, " + integer_text(r.surface_steiner_points) +
               " Steiner points";
    }
    if (r.nonpositive > 0) notes += "; " + integer_text(r.nonpositive) + " tets of volume <= 0";
  } else if (m.status == VolumeMeasurement::Status::failed) {
    c[0] = "FAIL";
    notes = m.note;
  } else {
    notes = "skipped: " + m.note;
  }
  std::printf("%-12s %6zu %8.2f %7zu | %-7s %9s %8s %10s %8s %6s | %6s %6s %6s %6s %6s %6s %6s | %5s | %s\n",
              row.name.c_str(), row.atoms, row.seconds_surface, row.surface_triangles,
              volume_backend_name(k), c[0].c_str(), c[1].c_str(), c[2].c_str(),
              c[3].c_str(), c[4].c_str(), c[5].c_str(), c[6].c_str(), c[7].c_str(), c[8].c_str(), c[9].c_str(),
              c[10].c_str(), c[11].c_str(), c[12].c_str(), notes.c_str());
  std::fflush(stdout);
}

std::string ratio_text(double value, int digits) { return std::isnan(value) ? "-" : decimal(value, digits); }

void print_volume_ratios(const VolumeRow& row) {
  for (std::size_t k = 1; k < volume_backend_count(); ++k) {
    std::printf("%-12s %s/%s: tets %s, backend time %s, total time %s\n", row.name.c_str(), volume_backend_name(k),
                volume_backend_name(0), ratio_text(tets_ratio(row, k), 2).c_str(),
                ratio_text(backend_seconds_ratio(row, k), 1).c_str(),
                ratio_text(total_seconds_ratio(row, k), 1).c_str());
  }
  std::fflush(stdout);
}

// What the volume stage promises, checked over the run: the molecular surface kept exactly,
// and the quality targets (reported when missed, never hidden). There is no speed goal.
struct VolumeChecks {
  GoalCheck exact, targets;
};

VolumeChecks check_volume(const std::vector<VolumeRow>& rows) {
  VolumeChecks checks;
  std::size_t runs = 0, exact = 0, met = 0;
  std::string not_exact, missed, missing;
  for (const VolumeRow& row : rows) {
    for (std::size_t k = 0; k < volume_backend_count(); ++k) {
      const std::string name = row.name + "/" + volume_backend_name(k);
      const VolumeMeasurement& m = row.runs[k];
      if (m.status != VolumeMeasurement::Status::ok) {
        missing += " " + name;
        continue;
      }
      ++runs;
      const bool all_met = std::all_of(m.result.targets, m.result.targets + m.result.target_count,
                                       [](const VolumeTarget& t) { return t.met != 0; });
      if (m.result.surface_exact) {
        ++exact;
      } else {
        not_exact += " " + name;
      }
      if (all_met) {
        ++met;
      } else {
        missed += " " + name;
      }
    }
  }
  checks.exact.checked = checks.targets.checked = runs > 0;
  checks.exact.met = runs > 0 && missing.empty() && exact == runs;
  checks.targets.met = runs > 0 && missing.empty() && met == runs;
  checks.exact.detail = std::to_string(exact) + " of " + std::to_string(runs) + " meshes exact";
  if (!not_exact.empty()) checks.exact.detail += "; not exact:" + not_exact;
  checks.targets.detail = std::to_string(met) + " of " + std::to_string(runs) + " meshes meet every target";
  if (!missed.empty()) checks.targets.detail += "; missed by:" + missed;
  if (!missing.empty()) {
    checks.exact.detail += "; not meshed:" + missing;
    checks.targets.detail += "; not meshed:" + missing;
  }
  return checks;
}

void print_volume_checks(const VolumeChecks& checks, const std::vector<VolumeRow>& rows) {
  std::printf("\nchecks (volume stage; there is no speed goal for it):\n");
  std::printf("  molecular surface kept exactly by every backend on every molecule: %s -- %s\n",
              verdict(checks.exact), checks.exact.detail.c_str());
  std::printf("  quality targets met by every backend on every molecule: %s -- %s\n", verdict(checks.targets),
              checks.targets.detail.c_str());
  // The settings each backend used, from its first finished run (the same on every molecule).
  for (std::size_t k = 0; k < volume_backend_count(); ++k) {
    for (const VolumeRow& row : rows) {
      if (row.runs[k].status != VolumeMeasurement::Status::ok) continue;
      std::printf("%s settings: %s\n", volume_backend_name(k), row.runs[k].result.settings);
      break;
    }
  }
}

Json volume_run_json(const VolumeMeasurement& m) {
  Json j = status_json(m);
  if (m.status != VolumeMeasurement::Status::ok) return j;
  const VolumeChildResult& r = m.result;
  j["settings"] = r.settings;
  j["seconds_domain"] = r.seconds_domain;
  j["seconds_backend"] = r.seconds_backend;
  j["seconds_checks"] = r.seconds_checks;
  j["seconds_total"] = r.seconds_total;
  Json phases = Json::object();
  for (int i = 0; i < r.phase_count; ++i) phases[r.phases[i].name] = r.phases[i].seconds;
  j["backend_phases"] = phases;
  j["peak_memory_mb"] = r.peak_mb;
  j["baseline_memory_mb"] = r.baseline_mb;
  j["tets"] = r.tets;
  j["vertices"] = r.vertices;
  j["quality"] = Json{{"min_dihedral_deg", r.min_dihedral},
                      {"max_dihedral_deg", r.max_dihedral},
                      {"radius_edge_max", r.radius_edge_max},
                      {"tets_dihedral_below_5", r.below_5},
                      {"tets_dihedral_below_10", r.below_10},
                      {"tets_dihedral_below_15", r.below_15},
                      {"tets_dihedral_above_165", r.above_165},
                      {"nonpositive_volumes", r.nonpositive}};
  j["conformity"] = Json{{"surface_exact", r.surface_exact != 0},
                         {"surface_triangles", r.surface_triangles},
                         {"triangles_missing", r.triangles_missing},
                         {"triangles_wrong_sides", r.triangles_wrong_sides},
                         {"extra_interface_faces", r.extra_interface_faces},
                         {"surface_points_moved", r.surface_points_moved},
                         {"surface_steiner_points", r.surface_steiner_points}};
  Json targets = Json::array();
  for (int i = 0; i < r.target_count; ++i) {
    const VolumeTarget& t = r.targets[i];
    targets.push_back(Json{{"name", t.name},
                           {"target", t.target},
                           {"achieved", t.achieved},
                           {"met", t.met != 0},
                           {"violating_tets", t.violating_tets},
                           {"violating_at_surface", t.violating_at_surface},
                           {"violating_all_vertices_on_surface", t.violating_all_surface}});
  }
  j["targets"] = targets;
  return j;
}

Json nullable(double value) { return std::isnan(value) ? Json(nullptr) : Json(value); }

Json volume_row_json(const VolumeRow& row) {
  Json j = row_molecule_json(row);
  if (!row.read_error.empty()) return j;
  j["surface"] = Json{{"seconds", row.seconds_surface},
                      {"triangles", row.surface_triangles},
                      {"vertices", row.surface_vertices},
                      {"shells", row.shells}};
  if (!row.surface_error.empty()) {
    j["surface"]["error"] = row.surface_error;
    return j;
  }
  for (std::size_t k = 0; k < volume_backend_count(); ++k) {
    j[volume_backend_name(k)] = volume_run_json(row.runs[k]);
  }
  for (std::size_t k = 1; k < volume_backend_count(); ++k) {
    j[std::string(volume_backend_name(k)) + "_over_" + volume_backend_name(0)] =
        Json{{"tets", nullable(tets_ratio(row, k))},
             {"seconds_backend", nullable(backend_seconds_ratio(row, k))},
             {"seconds_total", nullable(total_seconds_ratio(row, k))}};
  }
  return j;
}

Json volume_report_json(const BenchOptions& options, const std::vector<VolumeRow>& rows) {
  Json table = Json::array();
  for (const VolumeRow& row : rows) table.push_back(volume_row_json(row));
  Json volume_params = volume::parameters_json(volume::VolumeParameters{});
  volume_params.erase("backend");  // every backend, one after the other
  const VolumeChecks checks = check_volume(rows);
  Json bench_options = meshing_options_json(options);
  bench_options["volume_parameters"] = volume_params;
  Json report = report_json("volume", bench_options, table);
  report["checks"] = {{"surface_exact", goal_json(checks.exact)}, {"targets_met", goal_json(checks.targets)}};
  return report;
}

}  // namespace

int run_volume_bench(const BenchOptions& options) {
  const std::vector<fs::path> paths = resolve_molecules(options);
  surface::validate(options.rub);  // fail before any work
  const volume::VolumeParameters defaults;
  Progress progress(kProgram, options.quiet);
  std::printf("%s %s --volume: probe %g A, shrink %g, epsilon %g, gamma %g, placement factor %g, scaffold %s, "
              "repeat %d (fastest kept); the surface "
              "is meshed once in this process (surf = SkinModel + topology + rub_mesh), then each backend in its own "
              "process, one after the other\n"
              "same targets for every backend (VolumeParameters defaults): radius-edge %g, min dihedral %g deg, "
              "grading %g, cavities %s, outer boundary %s\n"
              "backend = the backend's own step, total = mesh_volume() (domain + backend + checks); MB = peak RSS of "
              "the backend's processes (the volume stage runs each backend in a child), the parent's pages at fork included;\n"
              "min/max = smallest/largest dihedral angle (deg), RE = largest radius-edge ratio, <5 <10 <15 >165 = "
              "tets with a dihedral angle below/above that (deg); exact = molecular surface kept exactly\n\n",
              kProgram, SKINMESH_VERSION, options.probe, options.shrink, options.rub.epsilon, options.rub.gamma,
              options.rub.placement_factor, options.rub.scaffold ? "on" : "off", options.repeat, defaults.radius_edge, defaults.min_dihedral, defaults.grading,
              volume::to_string(defaults.cavities), volume::to_string(defaults.outer_shape));
  print_volume_header();
  std::vector<VolumeRow> rows;
  for (const fs::path& path : paths) {
    rows.emplace_back();
    VolumeRow& row = rows.back();
    surface::RubResult rub;
    if (!mesh_row_surface(path, options, progress, row, rub)) {
      std::printf("%-12s %s: %s\n", row.name.c_str(), row.read_error.empty() ? "surface failed" : "cannot read",
                  row.read_error.empty() ? row.surface_error.c_str() : row.read_error.c_str());
      std::fflush(stdout);
      write_json_report(options, volume_report_json(options, rows));
      continue;
    }
    for (std::size_t k = 0; k < volume_backend_count(); ++k) {
      measure_volume_backend(rub, k, options, progress, row);
      print_volume_run(row, k);
      write_json_report(options, volume_report_json(options, rows));  // a stopped run still leaves its figures
    }
    print_volume_ratios(row);
  }
  print_volume_checks(check_volume(rows), rows);
  const bool all_meshed = std::all_of(rows.begin(), rows.end(), [](const VolumeRow& row) {
    return row.read_error.empty() && row.surface_error.empty() &&
           std::none_of(std::begin(row.runs), std::end(row.runs), [](const VolumeMeasurement& m) {
             return m.status == VolumeMeasurement::Status::failed;
           });
  });
  return all_meshed ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------

}  // namespace skinmesh::bench
