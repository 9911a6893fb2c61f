add_library(skinmesh_io
  src/input_error.cpp
  src/text_input.cpp
  src/molecule_checks.cpp
  src/bondi_radii.cpp
  src/read_molecule.cpp
  src/read_pqr.cpp
  src/read_xyzr.cpp
  src/read_pdb_mmcif.cpp
)
target_include_directories(skinmesh_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skinmesh_io PRIVATE skinmesh_warnings ZLIB::ZLIB)
