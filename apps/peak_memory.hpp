// Peak resident memory of this process, for the reports' "peak memory" figure.
#pragma once

namespace skinmesh::apps {

// Largest resident set size this process has had so far, in MB (2^20 bytes), from
// getrusage(RUSAGE_SELF).ru_maxrss. It never decreases, so it covers every phase run so far.
double peak_memory_mb();

}  // namespace skinmesh::apps
