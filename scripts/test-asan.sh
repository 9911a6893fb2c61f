#!/usr/bin/env bash
# Builds the fast test suites with AddressSanitizer and UndefinedBehaviorSanitizer (GCC, -O1)
# into build-asan/ and runs them through CTest. Any report fails the run: UBSan does not
# recover, ASan (with its leak checker) stops at the first error. The mesher, volume,
# output-safety and Poisson-Boltzmann suites are left to the Release run of scripts/test.sh:
# under the sanitizers they would take too long here.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$root/build-asan"
jobs="$(nproc 2>/dev/null || echo 2)"

# The readers' suite, the spatial grid's, the skin-model and topology suites, the surface
# writers and surface quality, and the mesher's Delaunay insertion held against CGAL's:
# minutes under the sanitizers, not the hour of the whole suite.
SUITES=(test_io test_hash_grid test_skin_model test_topology test_surface_io test_surface_quality test_rub_delaunay)
# Tests CTest knows in this build that are not GoogleTest cases of the suites above (the CLI
# scripts need the skinmesh binary, not built here); the
# reading-speed bound, which measures the Release build and not a sanitized one; and the
# skin-model and topology sweeps that take from half a minute to several minutes each under
# the sanitizers (their code is exercised by the other cases of the same suites). The suites
# not built here stand in CTest as NAME_NOT_BUILT placeholders (gtest_discover_tests). The
# reader case of bytes >= 0x80 in a PDB record runs into gemmi's signed shift (util.hpp), which
# this build halts on and the fuzz targets suppress (tests/fuzz/ubsan.supp says why).
EXCLUDE='^(pb_solver\..*|apbs_skin_maps|skinmesh_.*|Io\.MillionAtomXyzrGzIsFast|.*_NOT_BUILT'
EXCLUDE+='|IoBadInput\.GemmiLineNumberPastTheEndNamesNoLine'
EXCLUDE+='|SkinModelContinuity\.LocalLengthScaleIsContinuousOnTheSkin|SkinModel(Lipschitz|Projection|Curvature|Reference)\..*'
EXCLUDE+='|TopologyVsCgal\..*)$'

flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" "${launcher[@]}" "$@" >/dev/null
cmake --build "$build" -j "$jobs" --target "${SUITES[@]}"

export ASAN_OPTIONS="detect_stack_use_after_return=1:strict_init_order=1:check_initialization_order=1"
export UBSAN_OPTIONS="print_stacktrace=1"
cd "$build"
ctest --output-on-failure -j "$jobs" -E "$EXCLUDE"
