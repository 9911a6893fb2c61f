add_library(skinmesh_io
  src/input_error.cpp
  src/text_input.cpp
  src/molecule_checks.cpp
  src/bondi_radii.cpp
  src/read_molecule.cpp
  src/read_pqr.cpp
  src/read_xyzr.cpp
  src/read_pdb_mmcif.cpp
  src/write_surface_mesh.cpp
  src/write_surface_atomic.cpp
  src/write_surface_off.cpp
  src/write_surface_obj.cpp
  src/write_surface_ply.cpp
  src/write_surface_stl.cpp
  src/vtk_xml_writer.cpp
  src/write_surface_vtp.cpp
  src/vtk_pieces.cpp
  src/write_volume_mesh.cpp
  src/write_volume_vtu.cpp
  src/write_volume_gmsh.cpp
  src/write_volume_medit.cpp
  src/write_histogram_svg.cpp
)
target_include_directories(skinmesh_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The VTK XML files are written by our own writer (src/vtk_xml_writer.cpp) with zlib; VTK's
# readers are only needed by the tests that read them back.
target_link_libraries(skinmesh_io PRIVATE skinmesh_grid skinmesh_warnings ZLIB::ZLIB)
