// JSON form of the volume stage's parameters and result.
#include "skinmesh/volume/report_json.hpp"

namespace skinmesh::volume {

namespace {

Json vec_json(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json statistic_json(const Statistic& s) { return Json{{"min", s.min}, {"max", s.max}, {"mean", s.mean}}; }

Json histogram_json(const Histogram& h) {
  return Json{{"lo", h.lo}, {"hi", h.hi}, {"bins", h.counts.size()}, {"counts", h.counts}};
}

Json domain_json(const DomainInfo& d) {
  Json j{{"shape", to_string(d.shape)}, {"centre", vec_json(d.centre)}};
  if (d.shape == OuterShape::sphere) {
    j["radius"] = d.radius;
  } else {
    j["box_min"] = vec_json(d.box_min);
    j["box_max"] = vec_json(d.box_max);
  }
  j["molecule_radius"] = d.molecule_radius;
  j["min_clearance"] = d.min_clearance;
  j["volume"] = d.volume;
  j["shells_kept"] = d.shells_kept;
  j["surface_triangles"] = d.surface_triangles;
  j["outer_triangles"] = d.outer_triangles;
  j["surface_edge_mean"] = d.surface_edge_mean;
  j["outer_edge"] = d.outer_edge;
  return j;
}

Json regions_json(const QualityReport& q) {
  static const char* names[4] = {"", "molecule", "solvent", "cavity"};
  Json j = Json::object();
  for (int r = 1; r <= 3; ++r) {
    j[names[r]] = Json{{"id", r}, {"tets", q.region_tets[r]}, {"volume", q.region_volume[r]}};
  }
  return j;
}

Json quality_json(const QualityReport& q) {
  return Json{{"min_dihedral", statistic_json(q.min_dihedral)},
              {"max_dihedral", statistic_json(q.max_dihedral)},
              {"radius_edge", statistic_json(q.radius_edge)},
              {"radius_ratio", statistic_json(q.radius_ratio)},
              {"volume", statistic_json(q.volume)},
              {"tets_dihedral_below_5", q.dihedral_below_5},
              {"tets_dihedral_below_10", q.dihedral_below_10},
              {"tets_dihedral_below_15", q.dihedral_below_15},
              {"tets_dihedral_above_165", q.dihedral_above_165},
              {"nonpositive_volumes", q.nonpositive_volumes},
              {"dihedral_histogram_degrees", histogram_json(q.dihedral_histogram)},
              {"radius_edge_histogram", histogram_json(q.radius_edge_histogram)}};
}

Json conformity_json(const ConformityReport& c) {
  return Json{{"surface_exact", c.surface_exact},
              {"surface_triangles", c.surface_triangles},
              {"triangles_present", c.triangles_present},
              {"triangles_missing", c.triangles_missing},
              {"triangles_wrong_sides", c.triangles_wrong_sides},
              {"extra_interface_faces", c.extra_interface_faces},
              {"surface_points_moved", c.surface_points_moved},
              {"surface_steiner_points", c.surface_steiner_points},
              {"problems", c.problems}};
}

Json targets_json(const std::vector<TargetCheck>& targets) {
  Json j = Json::array();
  for (const TargetCheck& t : targets) {
    j.push_back(Json{{"name", t.name},
                     {"target", t.target},
                     {"achieved", t.achieved},
                     {"met", t.met},
                     {"violating_tets", t.violating_tets},
                     {"violating_at_surface", t.violating_at_surface},
                     {"violating_all_vertices_on_surface", t.violating_all_surface}});
  }
  return j;
}

Json curving_json(const CurvingReport& c) {
  return Json{{"order", c.order},
              {"edge_nodes", c.edge_nodes},
              {"skin_edges", c.skin_edges},
              {"sphere_edges", c.sphere_edges},
              {"curved_tets", c.curved_tets},
              {"straightened_tets", c.straightened_tets},
              {"straightened_edges", c.straightened_edges},
              {"unprojected_edges", c.unprojected_edges},
              {"max_skin_distance", c.max_skin_distance},
              {"max_sphere_distance", c.max_sphere_distance},
              {"min_scaled_jacobian", c.min_scaled_jacobian},
              {"invalid_tets", c.invalid_tets},
              {"seconds", c.seconds}};
}

}  // namespace

Json parameters_json(const VolumeParameters& p) {
  return Json{{"backend", to_string(p.backend)},
              {"cavities", to_string(p.cavities)},
              {"outer_shape", to_string(p.outer_shape)},
              {"margin", p.margin},
              {"radius_edge", p.radius_edge},
              {"min_dihedral", p.min_dihedral},
              {"max_volume", p.max_volume},
              {"grading", p.grading},
              {"allow_surface_steiner", p.allow_surface_steiner},
              {"tetgen_max_dihedral", p.tetgen_max_dihedral},
              {"tetgen_switches", p.tetgen_switches},
              {"cgal_odt", p.cgal_odt},
              {"cgal_lloyd", p.cgal_lloyd},
              {"cgal_perturb", p.cgal_perturb},
              {"cgal_exude", p.cgal_exude},
              {"cgal_optimizer_seconds", p.cgal_optimizer_seconds},
              {"gmsh_optimize_threshold", p.gmsh_optimize_threshold},
              {"gmsh_threads", p.gmsh_threads},
              {"backend_log", p.backend_log},
              {"order", p.order}};
}

Json result_json(const VolumeResult& r) {
  Json phases = Json::object();
  for (const auto& [name, seconds] : r.backend_phases) phases[name] = seconds;
  return Json{{"backend", to_string(r.backend)},
              {"backend_settings", r.backend_settings},
              {"domain", domain_json(r.domain)},
              {"tets", r.quality.tets},
              {"vertices", r.quality.vertices},
              {"surface_points", r.mesh.surface_points},
              {"boundary_triangles", r.mesh.boundary_triangles.size()},
              {"regions", regions_json(r.quality)},
              {"total_volume", r.quality.total_volume},
              {"domain_volume", r.quality.domain_volume},
              {"quality", quality_json(r.quality)},
              {"conformity", conformity_json(r.conformity)},
              {"targets", targets_json(r.targets)},
              {"targets_met", r.targets_met()},
              {"curving", curving_json(r.curving)},
              {"seconds", r.seconds()},
              {"timings",
               {{"domain", r.seconds_domain}, {"backend", r.seconds_backend}, {"checks", r.seconds_checks},
                {"curving", r.curving.seconds}}},
              {"backend_phases", phases},
              {"warnings", r.warnings}};
}

}  // namespace skinmesh::volume
