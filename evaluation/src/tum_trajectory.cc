// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/evaluation/tum_trajectory.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <stdexcept>

namespace mbfuse {

void WriteTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses) {
  std::ofstream out(path);
  if (!out) {
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  }
  out << "# timestamp tx ty tz qx qy qz qw\n" << std::fixed;
  for (const StampedPose& pose : poses) {
    const auto& t = pose.T_M_C.translation();
    const auto& q = pose.T_M_C.rotation();
    // Nanosecond stamps printed as seconds with all nine decimals, so they round-trip exactly.
    out << pose.t_ns / 1'000'000'000 << '.' << std::setw(9) << std::setfill('0')
        << pose.t_ns % 1'000'000'000 << std::setfill(' ') << std::setprecision(9) << ' ' << t.x()
        << ' ' << t.y() << ' ' << t.z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' '
        << q.w() << '\n';
  }
  if (!out) {
    throw std::runtime_error("error while writing " + path);
  }
}

}  // namespace mbfuse
