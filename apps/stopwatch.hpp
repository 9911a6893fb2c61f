// Wall-clock stopwatch for the per-phase timings in reports and progress lines.
#pragma once

#include <chrono>

namespace skinmesh::apps {

class Stopwatch {
 public:
  Stopwatch() : start_(Clock::now()) {}
  void restart() { start_ = Clock::now(); }
  // Seconds since construction or the last restart().
  double seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  // steady_clock: wall time that never jumps when the system clock is adjusted.
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
};

}  // namespace skinmesh::apps
