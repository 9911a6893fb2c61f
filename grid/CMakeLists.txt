# The spatial hash grid every library uses (header only): io's duplicate-atom search, the RUB
# mesher's sample and scaffold lookups, volume's protecting balls. Its own target because
# surface does not link io.
add_library(skinmesh_grid INTERFACE)
target_include_directories(skinmesh_grid INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skinmesh_grid INTERFACE tsl::robin_map)
