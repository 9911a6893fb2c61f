# The volume stage (issue: volume meshes). Empty library for now so the layout holds.
add_library(skinmesh_volume src/volume.cpp)
target_include_directories(skinmesh_volume PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skinmesh_volume PUBLIC skinmesh_surface PRIVATE skinmesh_warnings)
