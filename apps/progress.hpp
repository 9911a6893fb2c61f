// Progress lines on stderr for long work: "skinmesh: building skin model ... 0.84 s".
// Shown only when stderr is a terminal and the user did not ask for --quiet, so logs, pipes
// and scripts capturing stderr see only real warnings and errors.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <string>
#include <utility>

#include "stopwatch.hpp"

namespace skinmesh::apps {

class Progress {
 public:
  Progress(std::string program, bool quiet)
      : program_(std::move(program)), enabled_(!quiet && isatty(STDERR_FILENO) == 1) {}
  // A phase cut short by an exception would leave its line open, and the error message would
  // land on it; close it first.
  ~Progress() {
    if (line_open_) std::fputs(" stopped\n", stderr);
  }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Starts a phase; the line stays open until end() so the time lands next to its name.
  void begin(const std::string& phase) {
    phase_clock_.restart();
    if (!enabled_) return;
    std::fprintf(stderr, "%s: %s ...", program_.c_str(), phase.c_str());
    std::fflush(stderr);
    line_open_ = true;
  }

  // Ends the phase begun last and returns its wall time (measured even when not shown, so
  // callers can use the same figure in their report).
  double end() {
    const double seconds = phase_clock_.seconds();
    if (line_open_) std::fprintf(stderr, " %.2f s\n", seconds);
    line_open_ = false;
    return seconds;
  }

 private:
  std::string program_;
  bool enabled_;
  bool line_open_ = false;
  Stopwatch phase_clock_;
};

}  // namespace skinmesh::apps
