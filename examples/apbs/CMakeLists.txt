# The skin's dielectric maps for APBS, so that APBS solves on the surface skinmesh meshes
# (examples/pb_solver/apbs_compare.py).
add_executable(skin_dielectric_maps skin_dielectric_maps.cpp)
target_link_libraries(skin_dielectric_maps PRIVATE skinmesh_app_common skinmesh_warnings)
