// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <chrono>

namespace mbfuse {

/// Wall time since construction, for the per-stage timings every report and benchmark gives.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double ElapsedMs() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
        .count();
  }
  double ElapsedS() const { return 1e-3 * ElapsedMs(); }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace mbfuse
