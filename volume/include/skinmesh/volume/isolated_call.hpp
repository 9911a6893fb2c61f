// Runs a piece of work in a forked child process, so that a library which crashes on bad
// input (TetGen frees its memory and then throws; unwinding frees it again and the process
// dies with SIGSEGV, see ../shared/docs/backend-pitfalls.md) takes down only the child. The
// volume stage runs its crash-prone backends through it; skinmesh_bench runs every timed
// construction through it, for a peak memory of its own and a time or memory limit.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace skinmesh::volume {

// Bounds on the child; 0 = none.
struct IsolationLimits {
  unsigned seconds = 0;       // wall time: SIGALRM ends the child
  std::size_t memory_mb = 0;  // address space: allocation beyond it throws std::bad_alloc
};

struct IsolatedOutcome {
  bool finished = false;  // the child returned from the work and exited normally
  std::string payload;    // the bytes the work returned (when finished)
  std::string error;      // the work threw a C++ exception: its message (when !finished)
  int signal = 0;         // the child died from this signal
  unsigned timed_out_after = 0;  // ... SIGALRM from IsolationLimits::seconds: those seconds
  int exit_code = 0;      // the child exited with this code without finishing
  bool has_partial = false;  // the work sent a partial result before it ended
  std::string partial;       // the last one it sent
  std::string log;        // everything the child printed on stdout and stderr
};

// Lets the work send a partial result (the stages finished so far) on its way; the parent
// keeps the last one, so a child stopped late still reports its earlier stages.
using SendPartial = std::function<void(const std::string& bytes)>;

// The child applies the limits, runs work() with stdout and stderr captured into the log,
// sends back the string it returns through a pipe and exits at once (no destructors or atexit
// handlers of the parent's state run in it); it dies with the parent. std::bad_alloc is
// reported as the error "out of memory". Throws std::runtime_error only when fork or pipe fail.
IsolatedOutcome run_isolated(const std::function<std::string(const SendPartial&)>& work,
                             const IsolationLimits& limits);
// The same without partial results or limits.
IsolatedOutcome run_isolated(const std::function<std::string()>& work);

// Describes how the child ended, for error messages ("crashed (signal 11, Segmentation
// fault)", "timed out after 300 s", "exited with code 3").
std::string describe_failure(const IsolatedOutcome& outcome);

}  // namespace skinmesh::volume
