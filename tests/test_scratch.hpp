// Test helper: the folder for files a test program writes itself, one per process under the
// system's temporary folder (skinmesh_PROGRAM_PID), removed after the program's last test.
#pragma once

#include <errno.h>  // program_invocation_short_name (GNU)
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

#include <gtest/gtest.h>

namespace skinmesh_test {

inline std::filesystem::path scratch_dir() {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("skinmesh_" + std::string(program_invocation_short_name) + "_" +
                                     std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// A fresh empty folder of that name in scratch_dir(), so leftover files are easy to spot.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir = scratch_dir() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ignored;
    std::filesystem::remove_all(scratch_dir(), ignored);
  }
};
inline const ::testing::Environment* const kScratchCleanup =
    ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

}  // namespace skinmesh_test
