# The command-line program and the benchmark.

# CLI11 is header-only: use its package target when Debian's CMake config was found, else
# its headers straight from the include path.
if(TARGET CLI11::CLI11)
  set(SKINMESH_CLI11 CLI11::CLI11)
else()
  find_path(SKINMESH_CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
  add_library(skinmesh_cli11 INTERFACE)
  target_include_directories(skinmesh_cli11 SYSTEM INTERFACE ${SKINMESH_CLI11_INCLUDE_DIR})
  set(SKINMESH_CLI11 skinmesh_cli11)
endif()

# Helpers both programs use (peak memory, huge pages, the molecule input and mesher options,
# the surface pipeline, the pieces of a partitioned output).
add_library(skinmesh_app_common STATIC peak_memory.cpp molecule_input.cpp huge_pages.cpp mesher_options.cpp
  size_guard.cpp surface_pipeline.cpp mesh_pieces.cpp block_jobs.cpp)
target_include_directories(skinmesh_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(skinmesh_app_common
  PUBLIC skinmesh_io skinmesh_surface skinmesh_volume ${SKINMESH_CLI11} nlohmann_json::nlohmann_json
  PRIVATE skinmesh_warnings)

add_executable(skinmesh skinmesh.cpp volume_command.cpp compare_backends.cpp)
target_link_libraries(skinmesh PRIVATE
  skinmesh_app_common skinmesh_io skinmesh_surface skinmesh_volume
  ${SKINMESH_CLI11} nlohmann_json::nlohmann_json TBB::tbb skinmesh_warnings)
target_compile_definitions(skinmesh PRIVATE SKINMESH_VERSION="${PROJECT_VERSION}")

# One source a table (bench/*_table.cpp), what they share, and the goals in one table (goals.hpp).
add_executable(skinmesh_bench bench/main.cpp bench/common.cpp bench/cgal_skin.cpp bench/model_table.cpp
  bench/mesh_table.cpp bench/volume_table.cpp bench/scaling_table.cpp)
add_dependencies(skinmesh_bench skinmesh)  # --scaling runs the program itself
target_link_libraries(skinmesh_bench PRIVATE
  skinmesh_app_common skinmesh_io skinmesh_surface skinmesh_volume
  ${SKINMESH_CLI11} nlohmann_json::nlohmann_json CGAL::CGAL skinmesh_warnings)
target_compile_definitions(skinmesh_bench PRIVATE
  SKINMESH_VERSION="${PROJECT_VERSION}"
  SKINMESH_SHARED_DIR="${SKINMESH_SHARED_DIR}"
  SKINMESH_CLI_PATH="$<TARGET_FILE:skinmesh>")
