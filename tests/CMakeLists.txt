find_package(GTest REQUIRED)
include(GoogleTest)

# Each suite is its own executable so a crash in one does not hide the others.
function(skinmesh_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main skinmesh_warnings ${SKINMESH_TEST_LIBS})
  target_compile_definitions(${name} PRIVATE
    SKINMESH_SHARED_DIR="${SKINMESH_SHARED_DIR}"
    SKINMESH_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

set(SKINMESH_TEST_LIBS skinmesh_io)
skinmesh_test(test_io test_io.cpp)
# The spatial hash grid every library uses, against brute force.
set(SKINMESH_TEST_LIBS skinmesh_grid)
skinmesh_test(test_hash_grid test_hash_grid.cpp)

set(SKINMESH_TEST_LIBS skinmesh_surface CGAL::CGAL)
skinmesh_test(test_skin_model test_skin_model.cpp)
skinmesh_test(test_topology test_topology.cpp)
set(SKINMESH_TEST_LIBS skinmesh_surface skinmesh_io CGAL::CGAL)
skinmesh_test(test_cgal_oracle test_cgal_oracle.cpp)

# Surface writers (read back with VTK's reader for .vtp) and surface quality figures.
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
set(SKINMESH_TEST_LIBS skinmesh_io VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
skinmesh_test(test_surface_io test_surface_io.cpp)
set(SKINMESH_TEST_LIBS skinmesh_surface)
skinmesh_test(test_surface_quality test_surface_quality.cpp)
# The quality tests also compare one thread with two.
target_link_libraries(test_surface_quality PRIVATE TBB::tbb)
# What the mesher tests share (tests/support): inputs, an independent mesh analysis, the
# property checks of one mesh, meshing in a child with a deadline (volume's run_isolated),
# CGAL's skin mesher.
add_library(skinmesh_test_support STATIC support/rub_checks.cpp)
target_include_directories(skinmesh_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(skinmesh_test_support
  PUBLIC skinmesh_surface skinmesh_io CGAL::CGAL GTest::gtest
  PRIVATE skinmesh_volume skinmesh_warnings)
target_compile_definitions(skinmesh_test_support PRIVATE SKINMESH_SHARED_DIR="${SKINMESH_SHARED_DIR}")
set(SKINMESH_TEST_LIBS skinmesh_test_support skinmesh_surface skinmesh_io CGAL::CGAL)
skinmesh_test(test_rub_mesher test_rub_mesher.cpp)
# Meshing in blocks: the seams, the shells and determinism across thread counts.
set(SKINMESH_TEST_LIBS skinmesh_test_support skinmesh_surface skinmesh_io skinmesh_grid CGAL::CGAL)
skinmesh_test(test_rub_blocks test_rub_blocks.cpp)
set(SKINMESH_TEST_LIBS skinmesh_test_support skinmesh_surface skinmesh_io CGAL::CGAL)
# Random degenerate clusters, the inputs that failed before, and the coordinate bound.
skinmesh_test(test_degenerate_clusters test_degenerate_clusters.cpp)
# White-box: RubDelaunay reaches CGAL internals, so it is held against CGAL's public insertion.
set(SKINMESH_TEST_LIBS skinmesh_surface CGAL::CGAL tsl::robin_map skinmesh_grid)
skinmesh_test(test_rub_delaunay test_rub_delaunay.cpp)
target_include_directories(test_rub_delaunay PRIVATE ${PROJECT_SOURCE_DIR}/surface/src)
set(SKINMESH_TEST_LIBS skinmesh_volume skinmesh_surface skinmesh_io VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
skinmesh_test(test_volume test_volume.cpp)
# The rub volume backend; white-box for the hand-off (volume/src).
set(SKINMESH_TEST_LIBS skinmesh_volume skinmesh_surface skinmesh_io CGAL::CGAL tsl::robin_map skinmesh_grid)
skinmesh_test(test_rub_volume test_rub_volume.cpp)
target_include_directories(test_rub_volume PRIVATE ${PROJECT_SOURCE_DIR}/volume/src)
# Output safety: the writers and the command line (run as a program, so skinmesh is built first).
set(SKINMESH_TEST_LIBS skinmesh_io VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
skinmesh_test(test_output_safety test_output_safety.cpp)
add_dependencies(test_output_safety skinmesh)
target_compile_definitions(test_output_safety PRIVATE SKINMESH_CLI="$<TARGET_FILE:skinmesh>")

# `skinmesh surface -o NAME.pvtp`: the pieces read back with VTK's parallel reader.
set(SKINMESH_TEST_LIBS skinmesh_io VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
skinmesh_test(test_cli_pieces test_cli_pieces.cpp)
add_dependencies(test_cli_pieces skinmesh)
target_compile_definitions(test_cli_pieces PRIVATE SKINMESH_CLI="$<TARGET_FILE:skinmesh>"
  SKINMESH_EXAMPLES="${PROJECT_SOURCE_DIR}/examples")

# The Poisson-Boltzmann example (examples/pb_solver/, dolfinx) on meshes the skinmesh binary
# writes. Debian's interpreter is the one python3-dolfinx installs into; without dolfinx the
# script prints why and exits 77, which CTest reports as skipped (scripts/test.sh installs it).
set(SKINMESH_SOLVER_PYTHON "/usr/bin/python3" CACHE FILEPATH
    "Python interpreter with dolfinx 0.5 and VTK for the Poisson-Boltzmann example tests")
foreach(suite KirkwoodSeries BornIon KirkwoodSphere Refusals BornIonCurved KirkwoodCurved)
  add_test(NAME pb_solver.${suite}
           COMMAND ${SKINMESH_SOLVER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_pb_solver.py
                   $<TARGET_FILE:skinmesh> ${suite})
  # One at a time: they share the JIT cache of compiled forms and a 2-core machine.
  set_tests_properties(pb_solver.${suite} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 RESOURCE_LOCK dolfinx)
endforeach()

# The skin's dielectric maps for APBS (examples/apbs/) give APBS's own energy where both surfaces
# are one sphere; skipped (77) without apbs, which scripts/install-solver-deps.sh installs.
add_test(NAME apbs_skin_maps
         COMMAND ${SKINMESH_SOLVER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_apbs_maps.py
                 $<TARGET_FILE:skin_dielectric_maps>)
set_tests_properties(apbs_skin_maps PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# Exit codes of `skinmesh surface`: 0 for a sound mesh, 2 for coordinates beyond the precision
# bound, 4 for a mesh that fails its checks (not written; kept as NAME.failed.EXT on request).
add_test(NAME skinmesh_surface_exit_codes
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_surface_exit_codes.sh $<TARGET_FILE:skinmesh>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data ${PROJECT_SOURCE_DIR}/examples/gly.pqr
                 ${CMAKE_CURRENT_BINARY_DIR}/cli_surface_exit_codes)
set_tests_properties(skinmesh_surface_exit_codes PROPERTIES TIMEOUT 300)
# `skinmesh surface -o NAME.pvtp --pieces N`: the pieces and their index; --pieces refused for
# formats written whole.
add_test(NAME skinmesh_surface_pieces
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_surface_pieces.sh $<TARGET_FILE:skinmesh>
                 ${PROJECT_SOURCE_DIR}/examples/gly.pqr ${CMAKE_CURRENT_BINARY_DIR}/cli_surface_pieces)
set_tests_properties(skinmesh_surface_pieces PROPERTIES TIMEOUT 120)
# `skinmesh blocks plan | job | merge`: jobs as processes give the one-process mesh byte for
# byte; results missing, damaged or made for another molecule are refused.
add_test(NAME skinmesh_block_jobs
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_block_jobs.sh $<TARGET_FILE:skinmesh>
                 ${PROJECT_SOURCE_DIR}/examples/2lzt.pqr ${CMAKE_CURRENT_BINARY_DIR}/cli_block_jobs)
set_tests_properties(skinmesh_block_jobs PROPERTIES TIMEOUT 300)
# Exit code 4 of `skinmesh volume` (the mesh fails its checks: not written) and --keep-failed
# (written as NAME.failed.EXT), on a real TetGen run made to lose the surface.
add_test(NAME skinmesh_volume_exit_codes
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_volume_exit_codes.sh $<TARGET_FILE:skinmesh>
                 ${PROJECT_SOURCE_DIR}/examples/born-ion.pqr ${CMAKE_CURRENT_BINARY_DIR}/cli_volume_exit_codes)
set_tests_properties(skinmesh_volume_exit_codes PROPERTIES TIMEOUT 120)

# Second-order (curved) meshes: validity, nodes on the skin and the sphere, the writers read
# back with VTK's reader and gmsh's (libgmsh-dev), and `skinmesh volume --order`. libgmsh carries
# its own TetGen build, so libtet must come first on the link line or the tetgen backend would
# call gmsh's copy (it crashes: different layouts).
set(SKINMESH_TEST_LIBS skinmesh_volume skinmesh_surface skinmesh_io VTK::CommonCore VTK::CommonDataModel VTK::IOXML
    ${SKINMESH_TETGEN_LIBRARY} ${SKINMESH_GMSH_LIBRARY})
skinmesh_test(test_curved test_curved.cpp)
target_include_directories(test_curved SYSTEM PRIVATE ${SKINMESH_GMSH_INCLUDE_DIR})
add_dependencies(test_curved skinmesh)
target_compile_definitions(test_curved PRIVATE SKINMESH_CLI="$<TARGET_FILE:skinmesh>")
