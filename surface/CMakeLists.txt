add_library(skinmesh_surface
  src/skin_model.cpp
  src/skin_locate.cpp
  src/skin_intersect.cpp
  src/topology.cpp
)
target_include_directories(skinmesh_surface PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(skinmesh_surface PUBLIC Eigen3::Eigen PRIVATE CGAL::CGAL skinmesh_warnings)
