#include "huge_pages.hpp"

#include <unistd.h>

#include <cstdlib>
#include <cstring>

namespace skinmesh::apps {

void restart_with_huge_pages(char** argv) {
  if (std::getenv("GLIBC_TUNABLES") || std::getenv("SKINMESH_NO_HUGE_PAGES")) return;
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload && std::strstr(preload, "vgpreload")) return;  // Valgrind
  if (setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", 1) != 0) return;
  execv("/proc/self/exe", argv);
  unsetenv("GLIBC_TUNABLES");  // the exec failed: go on as we are
}

}  // namespace skinmesh::apps
