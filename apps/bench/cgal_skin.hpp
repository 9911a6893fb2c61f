// CGAL's skin surface on our balls, for the tables that time it next to ours (the default
// table and --mesh).
#pragma once

#include <vector>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Skin_surface_3.h>
#include <CGAL/Skin_surface_traits_3.h>

#include "skinmesh/io/molecule.hpp"

namespace skinmesh::bench {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalSkin = CGAL::Skin_surface_3<CGAL::Skin_surface_traits_3<Kernel>>;
using CgalWeightedPoint = CgalSkin::Weighted_point;

// CGAL gets exactly our balls: centre z_i, weight w_i = R_i^2 with R_i = sqrt(2)(r_i + probe).
// Skin_surface_base_3.h inserts weight / s when grow_balls is true; for s = 1/2 that turns the
// usual (r + probe)^2 into our weight, but for other s it would not, so we pass our weights and
// grow_balls = false. Atoms without a ball in our model (radius 0 with probe 0) are left out.
std::vector<CgalWeightedPoint> cgal_balls(const io::Molecule& molecule, double probe);

}  // namespace skinmesh::bench
