# libFuzzer targets of the molecule readers, one per format and one for gzipped input
# (configure with -DSKINMESH_FUZZ=ON and clang; scripts/fuzz.sh builds and runs them).
# The top level compiles io with the fuzzer's coverage and the sanitizers for this build.
foreach(target_and_name
        "pqr;input.pqr" "pdb;input.pdb" "mmcif;input.cif" "xyzr;input.xyzr" "gz;input.pqr.gz")
  list(GET target_and_name 0 format)
  list(GET target_and_name 1 file_name)
  add_executable(fuzz_read_${format} read_molecule_fuzzer.cpp)
  target_compile_definitions(fuzz_read_${format} PRIVATE SKINMESH_FUZZ_FILE_NAME="${file_name}")
  target_link_libraries(fuzz_read_${format} PRIVATE skinmesh_io skinmesh_warnings)
  target_link_options(fuzz_read_${format} PRIVATE -fsanitize=fuzzer)
endforeach()
