// --mesh: the surface-meshing table, then its goals (goals.hpp).
//
// Per molecule, two children: our pipeline (SkinModel, topology, RUB mesher; then the plain
// Delaunay triangulation of the final samples, timed after the mesher's peak memory is taken),
// and CGAL's skin mesher (Skin_surface_3, marching tetrahedra, then two subdivision steps,
// exactly what make_skin_surface_mesh_3 does, with a checkpoint after each step so a timeout in
// the second step still reports the first).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/Skin_surface_polyhedral_items_3.h>
#include <CGAL/mesh_skin_surface_3.h>
#include <CGAL/subdivide_skin_surface_mesh_3.h>

#include "bench/cgal_skin.hpp"
#include "bench/common.hpp"
#include "bench/goals.hpp"
#include "progress.hpp"
#include "stopwatch.hpp"
#include "surface_pipeline.hpp"

namespace skinmesh::bench {

namespace {

using apps::Progress;
using apps::Stopwatch;
using surface::Vec3;

using CgalPolyhedron = CGAL::Polyhedron_3<Kernel, CGAL::Skin_surface_polyhedral_items_3<CgalSkin>>;

// Minimum angle and the share of angles below 20 degrees, over all angles of all triangles.
struct Quality {
  std::size_t triangles = 0;
  double min_angle = 0.0;       // degrees
  double below_20_percent = 0.0;
};

class AngleTally {
 public:
  void add(const Vec3& p, const Vec3& q, const Vec3& r) {
    ++triangles_;
    for (const auto& [a, b, c] : {std::array<const Vec3*, 3>{&p, &q, &r}, std::array<const Vec3*, 3>{&q, &r, &p},
                                  std::array<const Vec3*, 3>{&r, &p, &q}}) {
      const Vec3 u = *b - *a, v = *c - *a;
      // atan2 of |u x v| and u.v stays accurate near 0 and 180 degrees, where acos does not.
      const double degrees = std::atan2(u.cross(v).norm(), u.dot(v)) * 180.0 / M_PI;
      min_angle_ = std::min(min_angle_, degrees);
      if (degrees < 20.0) ++below_20_;
    }
  }
  Quality quality() const {
    Quality q;
    q.triangles = triangles_;
    q.min_angle = triangles_ ? min_angle_ : 0.0;
    q.below_20_percent = triangles_ ? 100.0 * static_cast<double>(below_20_) / (3.0 * triangles_) : 0.0;
    return q;
  }

 private:
  std::size_t triangles_ = 0, below_20_ = 0;
  double min_angle_ = 180.0;
};

struct RubChildResult {
  double seconds_model = 0, seconds_topology = 0, seconds_mesh = 0;
  double seconds_mesh_delaunay = 0;  // part of seconds_mesh spent inserting samples
  double seconds_floor = 0;          // Delaunay_triangulation_3 of the final samples
  double peak_mb = 0;                // after meshing, before the floor
  double baseline_mb = 0;
  std::size_t vertices = 0, shells = 0;
  Quality quality;
};

struct CgalMeshChildResult {
  int steps = -1;            // subdivision steps finished (-1: not even the coarse mesh)
  double seconds_build = 0;  // Skin_surface_3
  double seconds[3] = {};    // cumulative: build + marching tetrahedra (+ 1, + 2 subdivisions)
  Quality quality[3];
  double peak_mb = 0, baseline_mb = 0;
};

using RubMeasurement = Measurement<RubChildResult>;
using CgalMeshMeasurement = Measurement<CgalMeshChildResult>;

void mesh_ours(const io::Molecule& molecule, const surface::SkinParameters& skin_params,
               const surface::RubParameters& rub_params, RubChildResult& result) {
  const apps::SkinSurface skin = apps::mesh_molecule_surface(molecule, skin_params, rub_params);
  result.seconds_model = skin.seconds.model;
  result.seconds_topology = skin.seconds.topology;
  result.seconds_mesh = skin.seconds.mesh;
  result.peak_mb = apps::peak_memory_mb();
  const surface::RubResult& mesh = skin.rub;
  result.seconds_mesh_delaunay = mesh.stats.seconds_delaunay;
  result.vertices = mesh.mesh.vertices.size();
  result.shells = skin.topology.shells.size();
  AngleTally tally;
  for (const auto& t : mesh.mesh.triangles) {
    tally.add(mesh.mesh.vertices[t[0]], mesh.mesh.vertices[t[1]], mesh.mesh.vertices[t[2]]);
  }
  result.quality = tally.quality();

  // The floor: CGAL's own bulk insertion (spatial sort, then insertion) of the same points.
  std::vector<Kernel::Point_3> points;
  points.reserve(mesh.mesh.vertices.size());
  for (const Vec3& p : mesh.mesh.vertices) points.emplace_back(p.x(), p.y(), p.z());
  const Stopwatch clock;
  CGAL::Delaunay_triangulation_3<Kernel> delaunay;
  delaunay.insert(points.begin(), points.end());
  result.seconds_floor = clock.seconds();
  if (delaunay.number_of_vertices() != points.size()) throw std::runtime_error("duplicate samples");
}

Quality polyhedron_quality(const CgalPolyhedron& poly) {
  AngleTally tally;
  for (auto f = poly.facets_begin(); f != poly.facets_end(); ++f) {
    std::vector<Vec3> corners;
    auto h = f->facet_begin();
    do {
      const auto& p = h->vertex()->point();
      corners.emplace_back(p.x(), p.y(), p.z());
    } while (++h != f->facet_begin());
    for (std::size_t k = 1; k + 1 < corners.size(); ++k) tally.add(corners[0], corners[k], corners[k + 1]);
  }
  return tally.quality();
}

void mesh_cgal(const std::vector<CgalWeightedPoint>& points, double shrink, CgalMeshChildResult& result,
               const Checkpoint& checkpoint) {
  if (points.empty()) throw std::invalid_argument("no balls");
  Stopwatch clock;  // runs through all steps; the quality passes are taken out again
  double untimed = 0.0;
  const CgalSkin skin(points.begin(), points.end(), shrink, /*grow_balls=*/false);
  result.seconds_build = clock.seconds();
  CgalPolyhedron poly;
  CGAL::mesh_skin_surface_3(skin, poly);
  for (int step = 0; step <= 2; ++step) {
    if (step > 0) CGAL::subdivide_skin_surface_mesh_3(skin, poly, 1);
    result.seconds[step] = clock.seconds() - untimed;
    const Stopwatch quality_clock;
    result.quality[step] = polyhedron_quality(poly);
    result.steps = step;
    result.peak_mb = apps::peak_memory_mb();
    checkpoint();
    untimed += quality_clock.seconds();
  }
}

struct MeshRow : RowMolecule {
  RubMeasurement ours;
  CgalMeshMeasurement cgal;
};

double pipeline_seconds(const RubChildResult& r) { return r.seconds_model + r.seconds_topology + r.seconds_mesh; }

double floor_ratio(const MeshRow& row) {
  if (row.ours.status != RubMeasurement::Status::ok) return std::numeric_limits<double>::quiet_NaN();
  return row.ours.result.seconds_mesh / std::max(row.ours.result.seconds_floor, 1e-9);
}

// Fastest run of each phase, as in the skin-model table; the figures of the mesh are the same
// in every run (the mesher is deterministic), the memory the largest.
void merge_rub(RubMeasurement& best, const RubMeasurement& next) {
  if (!both_succeeded(best, next)) return;
  RubChildResult& b = best.result;
  const RubChildResult& n = next.result;
  b.seconds_model = std::min(b.seconds_model, n.seconds_model);
  b.seconds_topology = std::min(b.seconds_topology, n.seconds_topology);
  b.seconds_mesh = std::min(b.seconds_mesh, n.seconds_mesh);
  b.seconds_mesh_delaunay = std::min(b.seconds_mesh_delaunay, n.seconds_mesh_delaunay);
  b.seconds_floor = std::min(b.seconds_floor, n.seconds_floor);
  b.peak_mb = std::max(b.peak_mb, n.peak_mb);
}

void merge_cgal_mesh(CgalMeshMeasurement& best, const CgalMeshMeasurement& next) {
  if (!both_succeeded(best, next)) return;
  best.result.seconds_build = std::min(best.result.seconds_build, next.result.seconds_build);
  for (int step = 0; step <= 2; ++step) {
    best.result.seconds[step] = std::min(best.result.seconds[step], next.result.seconds[step]);
  }
  best.result.peak_mb = std::max(best.result.peak_mb, next.result.peak_mb);
}

MeshRow measure_mesh_molecule(const fs::path& path, const BenchOptions& options, Progress& progress) {
  MeshRow row;
  io::Molecule molecule;
  if (!read_row_molecule(path, row, molecule)) return row;
  const surface::SkinParameters skin_params{options.probe, options.shrink};

  progress.begin(row.name + ": RUB mesher + Delaunay floor");
  const ChildWork<RubChildResult> ours = [&](RubChildResult& r, const Checkpoint&) {
    mesh_ours(molecule, skin_params, options.rub, r);
  };
  row.ours = measure_repeated(ours, options.repeat, volume::IsolationLimits{options.mesh_timeout, options.memory_limit_mb},
                              merge_rub);
  progress.end();

  row.cgal.note = cgal_skip_reason(options, row);
  if (row.cgal.note.empty()) {
    const std::vector<CgalWeightedPoint> points = cgal_balls(molecule, options.probe);
    progress.begin(row.name + ": CGAL skin mesh, 2 subdivisions");
    const ChildWork<CgalMeshChildResult> cgal = [&](CgalMeshChildResult& r, const Checkpoint& checkpoint) {
      mesh_cgal(points, options.shrink, r, checkpoint);
    };
    row.cgal = measure_repeated(cgal, options.repeat,
                                volume::IsolationLimits{options.cgal_timeout, options.memory_limit_mb}, merge_cgal_mesh);
    progress.end();
  }
  return row;
}

// ---------------------------------------------------------------------------------------------
// Table.

void print_mesh_header() {
  std::printf("%-14s %6s | %8s %8s %8s %6s %6s %7s | %8s %6s | %9s %8s %6s %6s | %9s %8s %6s %6s | %s\n", "",
              "", "RUB", "", "", "", "", "", "Delaunay", "", "CGAL 1sub", "", "", "", "CGAL 2sub", "", "", "", "");
  std::printf("%-14s %6s | %8s %8s %8s %6s %6s %7s | %8s %6s | %9s %8s %6s %6s | %9s %8s %6s %6s | %s\n",
              "molecule", "atoms", "mesh(s)", "total(s)", "tris", "min", "<20%", "MB", "floor(s)", "ratio",
              "total(s)", "tris", "min", "<20%", "total(s)", "tris", "min", "<20%", "notes");
}

// CGAL's marching-tetrahedra triangles reach 1e-5 degrees; two decimals would print them as 0.
std::string angle_text(double degrees) {
  char text[32];
  std::snprintf(text, sizeof text, degrees >= 0.01 || degrees == 0.0 ? "%.2f" : "%.0e", degrees);
  return text;
}

void print_mesh_row(const MeshRow& row) {
  if (!row.read_error.empty()) {
    std::printf("%-14s cannot read: %s\n", row.name.c_str(), row.read_error.c_str());
    std::fflush(stdout);
    return;
  }
  std::string c[16];
  for (std::string& s : c) s = "-";
  std::string notes;
  if (row.ours.status == RubMeasurement::Status::ok) {
    const RubChildResult& r = row.ours.result;
    c[0] = decimal(r.seconds_mesh, 3);
    c[1] = decimal(pipeline_seconds(r), 3);
    c[2] = integer_text(r.quality.triangles);
    c[3] = angle_text(r.quality.min_angle);
    c[4] = decimal(r.quality.below_20_percent, 3);
    c[5] = decimal(r.peak_mb, 0);
    c[6] = decimal(r.seconds_floor, 3);
    c[7] = decimal(floor_ratio(row), 1);
    notes = integer_text(r.shells) + " shells, " + integer_text(r.vertices) + " vertices";
  } else if (row.ours.status == RubMeasurement::Status::failed) {
    c[0] = "FAIL";
    notes = "RUB: " + row.ours.note;
  }
  const CgalMeshChildResult& g = row.cgal.result;
  for (int step = 1; step <= 2; ++step) {
    const int k = 8 + 4 * (step - 1);
    if (row.cgal.status == CgalMeshMeasurement::Status::skipped) continue;
    if (g.steps < step) {
      c[k] = "FAIL";
      continue;
    }
    c[k] = decimal(g.seconds[step], 2);
    c[k + 1] = integer_text(g.quality[step].triangles);
    c[k + 2] = angle_text(g.quality[step].min_angle);
    c[k + 3] = decimal(g.quality[step].below_20_percent, 1);
  }
  if (row.cgal.status == CgalMeshMeasurement::Status::failed) {
    notes += (notes.empty() ? "" : "; ") + std::string("CGAL: ") + row.cgal.note;
  } else if (row.cgal.status == CgalMeshMeasurement::Status::skipped && !row.cgal.note.empty()) {
    notes += (notes.empty() ? "" : "; ") + std::string("CGAL skipped: ") + row.cgal.note;
  }
  std::printf("%-14s %6zu | %8s %8s %8s %6s %6s %7s | %8s %6s | %9s %8s %6s %6s | %9s %8s %6s %6s | %s\n",
              row.name.c_str(), row.atoms, c[0].c_str(), c[1].c_str(), c[2].c_str(), c[3].c_str(), c[4].c_str(),
              c[5].c_str(), c[6].c_str(), c[7].c_str(), c[8].c_str(), c[9].c_str(), c[10].c_str(), c[11].c_str(),
              c[12].c_str(), c[13].c_str(), c[14].c_str(), c[15].c_str(), notes.c_str());
  std::fflush(stdout);
}

// ---------------------------------------------------------------------------------------------
// Goals. A goal over "every molecule" is met only when every molecule of the run was measured;
// a goal about one molecule is not checked when it is not in the run.

struct MeshGoalChecks {
  GoalCheck min_angle, floor_ratio, small, rate, large;
};

// The two goals over every molecule: the smallest angle and the mesh / floor ratio.
void check_every_molecule(const std::vector<MeshRow>& rows, MeshGoalChecks& goals) {
  char text[200];
  double worst = HUGE_VAL, worst_ratio = 0.0;
  std::string worst_name, worst_ratio_name, missing;
  std::size_t measured = 0;
  for (const MeshRow& row : rows) {
    if (row.ours.status != RubMeasurement::Status::ok) {
      missing += " " + row.name;
      continue;
    }
    ++measured;
    if (row.ours.result.quality.min_angle < worst) {
      worst = row.ours.result.quality.min_angle;
      worst_name = row.name;
    }
    if (floor_ratio(row) > worst_ratio) {
      worst_ratio = floor_ratio(row);
      worst_ratio_name = row.name;
    }
  }
  goals.min_angle.checked = goals.floor_ratio.checked = measured > 0;
  goals.min_angle.met = measured > 0 && missing.empty() && worst >= kMeshGoals.min_angle;
  goals.floor_ratio.met = measured > 0 && missing.empty() && worst_ratio <= kMeshGoals.floor_ratio;
  std::snprintf(text, sizeof text, "smallest %.2f deg (%s) over %zu molecules", worst, worst_name.c_str(),
                measured);
  goals.min_angle.detail = measured ? text : "no molecule meshed";
  std::snprintf(text, sizeof text, "largest mesh/floor %.2fx (%s) over %zu molecules", worst_ratio,
                worst_ratio_name.c_str(), measured);
  goals.floor_ratio.detail = measured ? text : "no molecule meshed";
  if (!missing.empty()) {
    goals.min_angle.detail += "; not meshed:" + missing;
    goals.floor_ratio.detail += "; not meshed:" + missing;
  }
}

// The goal about the small or the large molecule, on its row.
void check_named_molecule(const MeshRow& row, GoalCheck& goal) {
  goal.checked = true;
  if (row.ours.status != RubMeasurement::Status::ok) {
    goal.met = false;
    goal.detail = row.name + ": " + (row.ours.note.empty() ? "not meshed" : row.ours.note);
    return;
  }
  const RubChildResult& r = row.ours.result;
  char text[200];
  if (row.name == kMeshGoals.small_molecule) {
    goal.met = pipeline_seconds(r) < kMeshGoals.small_seconds;
    std::snprintf(text, sizeof text, "%s model + topology + mesh %.3f s (mesh alone %.3f s)", row.name.c_str(),
                  pipeline_seconds(r), r.seconds_mesh);
  } else {
    goal.met = pipeline_seconds(r) < kMeshGoals.large_seconds && r.peak_mb <= kMeshGoals.large_mb;
    std::snprintf(text, sizeof text, "%s model + topology + mesh %.2f s, peak %.0f MB", row.name.c_str(),
                  pipeline_seconds(r), r.peak_mb);
  }
  goal.detail = text;
}

// A whole number with thousands separators, as the goals print it: 200000 -> "200,000".
std::string with_separators(double value) {
  std::string digits = std::to_string(static_cast<long long>(std::llround(value)));
  for (int at = static_cast<int>(digits.size()) - 3; at > 0; at -= 3) digits.insert(static_cast<std::size_t>(at), ",");
  return digits;
}

MeshGoalChecks check_mesh_goals(const std::vector<MeshRow>& rows) {
  MeshGoalChecks goals;
  check_every_molecule(rows, goals);
  goals.small.detail = std::string(kMeshGoals.small_molecule) + " not in this run";
  goals.large.detail = std::string(kMeshGoals.large_molecule) + " not in this run";
  const std::string rate_triangles = with_separators(kMeshGoals.rate_triangles);
  goals.rate.detail = "no mesh of >= " + rate_triangles + " triangles in this run";
  std::string rate_detail;
  for (const MeshRow& row : rows) {
    if (row.name == kMeshGoals.small_molecule) check_named_molecule(row, goals.small);
    if (row.name == kMeshGoals.large_molecule) check_named_molecule(row, goals.large);
    // Meshing rate, judged on every mesh at least as large as the goal's: the time scaled to
    // its number of triangles.
    if (row.ours.status == RubMeasurement::Status::ok &&
        row.ours.result.quality.triangles >= kMeshGoals.rate_triangles) {
      const RubChildResult& r = row.ours.result;
      const double scaled = pipeline_seconds(r) * kMeshGoals.rate_triangles / static_cast<double>(r.quality.triangles);
      if (!goals.rate.checked) goals.rate.met = true;
      goals.rate.checked = true;
      goals.rate.met = goals.rate.met && scaled < kMeshGoals.rate_seconds;
      char text[200];
      std::snprintf(text, sizeof text, "%s%s %.2f s per %s triangles (%zu in %.2f s)",
                    rate_detail.empty() ? "" : "; ", row.name.c_str(), scaled, rate_triangles.c_str(),
                    r.quality.triangles, pipeline_seconds(r));
      rate_detail += text;
    }
  }
  if (goals.rate.checked) goals.rate.detail = rate_detail;
  return goals;
}

void print_mesh_goals(const MeshGoalChecks& c) {
  const MeshGoals& g = kMeshGoals;
  std::printf("\ngoals (RUB mesher; 'total' = model + topology + mesh):\n");
  std::printf("  min angle >= %g deg on every molecule: %s -- %s\n", g.min_angle, verdict(c.min_angle),
              c.min_angle.detail.c_str());
  std::printf("  mesh time within %gx of the Delaunay floor on every molecule: %s -- %s\n", g.floor_ratio,
              verdict(c.floor_ratio), c.floor_ratio.detail.c_str());
  std::printf("  %s total under %g s: %s -- %s\n", g.small_molecule, g.small_seconds, verdict(c.small),
              c.small.detail.c_str());
  std::printf("  a %s-triangle mesh under %g s: %s -- %s\n", with_separators(g.rate_triangles).c_str(), g.rate_seconds,
              verdict(c.rate),
              c.rate.detail.c_str());
  std::printf("  %s total under %g s within %g MB: %s -- %s\n", g.large_molecule, g.large_seconds, g.large_mb,
              verdict(c.large), c.large.detail.c_str());
}

// ---------------------------------------------------------------------------------------------
// JSON.

Json quality_json(const Quality& q) {
  return Json{{"triangles", q.triangles}, {"min_angle_deg", q.min_angle}, {"angles_below_20_percent", q.below_20_percent}};
}

Json rub_json(const MeshRow& row) {
  Json ours = status_json(row.ours);
  if (row.ours.status != RubMeasurement::Status::ok) return ours;
  const RubChildResult& r = row.ours.result;
  ours["seconds_model"] = r.seconds_model;
  ours["seconds_topology"] = r.seconds_topology;
  ours["seconds_mesh"] = r.seconds_mesh;
  ours["seconds_mesh_delaunay_insertion"] = r.seconds_mesh_delaunay;
  ours["seconds_total"] = pipeline_seconds(r);
  ours["peak_memory_mb"] = r.peak_mb;
  ours["baseline_memory_mb"] = r.baseline_mb;
  ours["vertices"] = r.vertices;
  ours["shells"] = r.shells;
  ours["quality"] = quality_json(r.quality);
  ours["delaunay_floor_seconds"] = r.seconds_floor;
  ours["mesh_over_floor"] = floor_ratio(row);
  return ours;
}

Json cgal_mesh_json(const CgalMeshMeasurement& m) {
  Json cgal = status_json(m);
  if (m.status == CgalMeshMeasurement::Status::skipped || m.result.steps < 0) return cgal;
  const CgalMeshChildResult& g = m.result;
  cgal["seconds_skin_surface_3"] = g.seconds_build;
  cgal["peak_memory_mb"] = g.peak_mb;
  Json steps = Json::array();
  for (int step = 0; step <= g.steps; ++step) {
    Json s = quality_json(g.quality[step]);
    s["subdivisions"] = step;
    s["seconds_total"] = g.seconds[step];
    steps.push_back(s);
  }
  cgal["steps"] = steps;
  return cgal;
}

Json mesh_row_json(const MeshRow& row) {
  Json j = row_molecule_json(row);
  if (!row.read_error.empty()) return j;
  j["rub"] = rub_json(row);
  j["cgal_skin_mesh"] = cgal_mesh_json(row.cgal);
  return j;
}

Json mesh_report_json(const BenchOptions& options, const std::vector<MeshRow>& rows) {
  Json table = Json::array();
  for (const MeshRow& row : rows) table.push_back(mesh_row_json(row));
  const MeshGoalChecks c = check_mesh_goals(rows);
  Json bench_options = meshing_options_json(options);
  bench_options["mesh_timeout_seconds"] = options.mesh_timeout;
  Json report = report_json("mesh", bench_options, table);
  const MeshGoals& g = kMeshGoals;
  report["goals"] = {{g.min_angle_key, goal_json(c.min_angle)},
                     {g.floor_ratio_key, goal_json(c.floor_ratio)},
                     {g.small_key, goal_json(c.small)},
                     {g.rate_key, goal_json(c.rate)},
                     {g.large_key, goal_json(c.large)}};
  return report;
}

}  // namespace

int run_mesh_bench(const BenchOptions& options) {
  const std::vector<fs::path> paths = resolve_molecules(options);
  surface::validate(options.rub);  // fail before any child runs
  Progress progress(kProgram, options.quiet);
  std::printf("%s %s --mesh: probe %g A, shrink %g, epsilon %g, gamma %g, placement factor %g, scaffold %s, "
              "repeat %d (fastest kept); each "
              "construction in its own process, MB = its peak RSS\n"
              "RUB mesh = rub_mesh() alone, total = SkinModel + topology + rub_mesh(); Delaunay floor = "
              "CGAL Delaunay_triangulation_3 of our final samples (bulk insertion), ratio = mesh / floor;\n"
              "CGAL = Skin_surface_3 + mesh_skin_surface_3 + n subdivision steps (make_skin_surface_mesh_3), "
              "on the same balls; min = minimum angle (deg), <20%% = share of angles below 20 deg\n\n",
              kProgram, SKINMESH_VERSION, options.probe, options.shrink, options.rub.epsilon, options.rub.gamma,
              options.rub.placement_factor, options.rub.scaffold ? "on" : "off", options.repeat);
  print_mesh_header();
  std::vector<MeshRow> rows;
  for (const fs::path& path : paths) {
    rows.push_back(measure_mesh_molecule(path, options, progress));
    print_mesh_row(rows.back());
    write_json_report(options, mesh_report_json(options, rows));
  }
  print_mesh_goals(check_mesh_goals(rows));
  const bool all_meshed = std::all_of(rows.begin(), rows.end(), [](const MeshRow& row) {
    return row.read_error.empty() && row.ours.status == RubMeasurement::Status::ok;
  });
  return all_meshed ? 0 : 1;
}

}  // namespace skinmesh::bench
