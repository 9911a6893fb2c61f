// Runs a piece of work in a forked child process, so that a library which crashes on bad
// input (TetGen frees its memory and then throws; unwinding frees it again and the process
// dies with SIGSEGV, see ../shared/docs/backend-pitfalls.md) takes down only the child.
#pragma once

#include <functional>
#include <string>

namespace skinmesh::volume::detail {

struct IsolatedOutcome {
  bool finished = false;  // the child returned from the work and exited normally
  std::string payload;    // the bytes the work returned (when finished)
  std::string error;      // the work threw a C++ exception: its message (when !finished)
  int signal = 0;         // the child died from this signal
  int exit_code = 0;      // the child exited with this code without finishing
  std::string log;        // everything the child printed on stdout and stderr
};

// The child runs work() with stdout and stderr captured into the log, sends back the string
// it returns through a pipe and exits at once (no destructors or atexit handlers of the
// parent's state run in it). Throws std::runtime_error only when fork or pipe fail.
IsolatedOutcome run_isolated(const std::function<std::string()>& work);

// Describes how the child ended, for error messages ("killed by signal 11 (Segmentation
// fault)", "exited with code 3").
std::string describe_failure(const IsolatedOutcome& outcome);

}  // namespace skinmesh::volume::detail
