// Text form of the volume stage's result, aligned like the other skinmesh reports.
#include <iomanip>

#include "skinmesh/volume/report.hpp"

namespace skinmesh::volume {

namespace {

std::ostream& label(std::ostream& out, const char* name) {
  return out << std::left << std::setw(14) << name << std::right;
}

const char* yes_no(bool value) { return value ? "yes" : "NO"; }

}  // namespace

void print_result(std::ostream& out, const VolumeResult& r) {
  const auto& d = r.domain;
  const auto& q = r.quality;
  out << std::fixed << std::setprecision(2);
  label(out, "backend") << r.backend_settings << '\n';
  label(out, "domain") << to_string(d.shape);
  if (d.shape == OuterShape::sphere) {
    out << " of radius " << d.radius << " A";
  } else {
    out << ' ' << (d.box_max - d.box_min).x() << " x " << (d.box_max - d.box_min).y() << " x "
        << (d.box_max - d.box_min).z() << " A";
  }
  out << ", " << d.min_clearance << " A from the surface; " << d.shells_kept << " shells, "
      << d.surface_triangles << " surface + " << d.outer_triangles << " outer triangles\n";
  label(out, "mesh") << q.tets << " tets, " << q.vertices << " vertices ("
                     << q.vertices - r.mesh.surface_points << " added), "
                     << r.mesh.boundary_triangles.size() << " boundary triangles\n";
  label(out, "regions") << std::setprecision(3) << "molecule " << q.region_volume[1] << " A^3 ("
                        << q.region_tets[1] << " tets), solvent " << q.region_volume[2] << " A^3 ("
                        << q.region_tets[2] << "), cavity " << q.region_volume[3] << " A^3 ("
                        << q.region_tets[3] << ")\n";
  label(out, "") << "sum " << q.total_volume << " A^3, domain " << q.domain_volume << " A^3; "
                 << q.nonpositive_volumes << " tets with volume <= 0\n";
  label(out, "dihedral") << std::setprecision(2) << "min " << q.min_dihedral.min << ", max "
                         << q.max_dihedral.max << " deg (mean of tet minima " << q.min_dihedral.mean
                         << "); tets below 5/10/15 deg: " << q.dihedral_below_5 << "/"
                         << q.dihedral_below_10 << "/" << q.dihedral_below_15 << ", above 165: "
                         << q.dihedral_above_165 << '\n';
  label(out, "radius-edge") << std::setprecision(3) << "max " << q.radius_edge.max << ", mean "
                            << q.radius_edge.mean << "; radius ratio min " << q.radius_ratio.min
                            << "; tet volume " << q.volume.min << " .. " << q.volume.max << " A^3\n";
  const auto& c = r.conformity;
  label(out, "surface") << "kept exactly: " << yes_no(c.surface_exact) << " (" << c.triangles_present
                        << " of " << c.surface_triangles << " triangles present, "
                        << c.surface_steiner_points << " new points on it)\n";
  for (const auto& problem : c.problems) label(out, "") << problem << '\n';
  for (const auto& t : r.targets) {
    label(out, &t == &r.targets.front() ? "targets" : "")
        << t.name << " " << std::setprecision(3) << t.target << ": worst " << t.achieved << ", "
        << (t.met ? "met" : "MISSED");
    if (!t.met) {
      out << " by " << t.violating_tets << " tets (" << t.violating_at_surface << " at the surface, "
          << t.violating_all_surface << " with all vertices on it)";
    }
    out << '\n';
  }
  const auto& k = r.curving;
  if (k.order == 2) {
    label(out, "order 2") << k.edge_nodes << " edge nodes; " << k.skin_edges << " on the skin (max distance "
                          << std::scientific << std::setprecision(1) << k.max_skin_distance << " A), "
                          << k.sphere_edges << " on the outer sphere (" << k.max_sphere_distance << " A)"
                          << std::fixed << '\n';
    label(out, "") << k.curved_tets << " curved tets; " << k.straightened_tets << " straightened ("
                   << k.straightened_edges << " edges), " << k.unprojected_edges << " edges not projected; "
                   << "min scaled Bezier Jacobian " << std::setprecision(3) << k.min_scaled_jacobian << ", "
                   << k.invalid_tets << " invalid\n";
  }
  label(out, "time") << std::setprecision(3) << "domain " << r.seconds_domain << " s, backend "
                     << r.seconds_backend << " s, checks " << r.seconds_checks << " s";
  if (k.order == 2) out << ", curving " << k.seconds << " s";
  out << '\n';
  for (const auto& [name, seconds] : r.backend_phases) label(out, "") << name << ' ' << seconds << " s\n";
  for (const auto& w : r.warnings) label(out, "warning") << w << '\n';
}

}  // namespace skinmesh::volume
