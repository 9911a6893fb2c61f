#include "peak_memory.hpp"

#include <sys/resource.h>

namespace skinmesh::apps {

double peak_memory_mb() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) {
    return 0.0;  // cannot fail for RUSAGE_SELF on Linux; 0 reads as "unknown" in a report
  }
  // Linux reports ru_maxrss in kilobytes (macOS would report bytes; we build on Linux only).
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

}  // namespace skinmesh::apps
