# The volume stage: tet meshes of molecule, solvent and cavities with the RUB surface kept,
# through TetGen, CGAL Mesh_3 or gmsh (HXT).

# Debian's libtet1.5-dev ships the library and tetgen.h without a CMake package.
find_path(SKINMESH_TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(SKINMESH_TETGEN_LIBRARY NAMES tet REQUIRED)
# Debian's libgmsh-dev (gmsh 4.8): gmsh.h and libgmsh, no CMake package either.
find_path(SKINMESH_GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(SKINMESH_GMSH_LIBRARY NAMES gmsh REQUIRED)

add_library(skinmesh_volume
  src/volume.cpp
  src/domain.cpp
  src/outer_boundary.cpp
  src/region_seeds.cpp
  src/isolated_call.cpp
  src/sizing.cpp
  src/tetgen_backend.cpp
  src/cgal_backend.cpp
  src/protecting_balls.cpp
  src/rub_handoff.cpp
  src/rub_refine.cpp
  src/rub_improve.cpp
  src/rub_backend.cpp
  src/tet_shape.cpp
  src/gmsh_backend.cpp
  src/backend_table.cpp
  src/self_intersections.cpp
  src/tet_faces.cpp
  src/finish_mesh.cpp
  src/conformity.cpp
  src/quality.cpp
  src/curve_mesh.cpp
  src/to_tet_mesh_data.cpp
  src/report_json.cpp
  src/report_text.cpp
)
target_include_directories(skinmesh_volume PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(skinmesh_volume SYSTEM PRIVATE ${SKINMESH_TETGEN_INCLUDE_DIR} ${SKINMESH_GMSH_INCLUDE_DIR})
target_link_libraries(skinmesh_volume
  PUBLIC skinmesh_surface skinmesh_io
  PRIVATE nlohmann_json::nlohmann_json CGAL::CGAL ${SKINMESH_TETGEN_LIBRARY} ${SKINMESH_GMSH_LIBRARY} tsl::robin_map skinmesh_grid skinmesh_warnings)
