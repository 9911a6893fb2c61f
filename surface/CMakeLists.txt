add_library(skinmesh_surface
  src/skin_model.cpp
  src/skin_locate.cpp
  src/skin_intersect.cpp
  src/alpha_complex.cpp
  src/topology.cpp
  src/rub_mesher.cpp
  src/rub_delaunay.cpp
  src/rub_candidates.cpp
  src/rub_front.cpp
  src/rub_point_placement.cpp
  src/rub_cleanup.cpp
  src/rub_scaffold.cpp
  src/rub_blocks.cpp
  src/rub_block_jobs.cpp
  src/sample_estimate.cpp
  src/surface_quality.cpp
)
# The mixed-complex walk relies on both cells of a facet evaluating their one stored plane
# bit-identically: forbid contracting a*b+c into FMAs differently at different inlined call sites.
target_compile_options(skinmesh_surface PRIVATE -ffp-contract=off)
target_include_directories(skinmesh_surface PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(skinmesh_surface PUBLIC Eigen3::Eigen PRIVATE CGAL::CGAL TBB::tbb tsl::robin_map skinmesh_grid skinmesh_warnings)
