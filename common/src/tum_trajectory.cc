// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/common/tum_trajectory.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "mbfuse/common/atomic_file.h"

namespace mbfuse {

std::string FormatSeconds(int64_t t_ns, int decimals) {
  std::ostringstream out;
  out << t_ns / 1'000'000'000;
  if (decimals > 0) {
    int64_t fraction = t_ns % 1'000'000'000;
    for (int i = decimals; i < 9; ++i) fraction /= 10;
    std::string digits = std::to_string(fraction);
    out << '.' << std::string(static_cast<size_t>(decimals) - digits.size(), '0') << digits;
  }
  return out.str();
}

namespace {

constexpr const char* kTumHeader = "# timestamp tx ty tz qx qy qz qw\n";

std::string TumLine(const StampedPose& pose) {
  std::ostringstream out;
  const auto& t = pose.T_M_C.translation();
  const auto& q = pose.T_M_C.rotation();
  // Nanosecond stamps printed as seconds with all nine decimals, so they round-trip exactly.
  out << std::fixed << FormatSeconds(pose.t_ns, 9) << std::setprecision(9) << ' ' << t.x() << ' '
      << t.y() << ' ' << t.z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w()
      << '\n';
  return out.str();
}

}  // namespace

void WriteTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses) {
  std::string text = kTumHeader;
  for (const StampedPose& pose : poses) text += TumLine(pose);
  WriteFileAtomically(path, text);
}

TumTrajectoryWriter::TumTrajectoryWriter(const std::string& path)
    : path_(path), out_(path, std::ios::binary | std::ios::trunc) {
  if (!out_)
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  out_ << kTumHeader << std::flush;
}

void TumTrajectoryWriter::Append(const StampedPose& pose) {
  out_ << TumLine(pose) << std::flush;
  if (!out_)
    throw std::runtime_error("error while writing " + path_);
}

bool ParseSecondsToNs(const std::string& text, int64_t* t_ns) {
  // Parse digits exactly instead of through a double: 1.7e9 s has only ~7 digits left after the
  // decimal point in a double, so round trips of nanosecond stamps would not be exact.
  size_t i = 0;
  int64_t seconds = 0;
  int64_t fraction_ns = 0;
  bool any_digit = false;
  constexpr int64_t kNsPerS = 1'000'000'000;
  constexpr int64_t kMaxSeconds = std::numeric_limits<int64_t>::max() / kNsPerS;
  while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
    seconds = seconds * 10 + (text[i] - '0');
    if (seconds > kMaxSeconds)
      return false;  // Beyond int64 nanoseconds (and before seconds * 10 could overflow).
    any_digit = true;
    ++i;
  }
  if (i < text.size() && text[i] == '.') {
    ++i;
    int64_t scale = 100'000'000;
    int64_t round_digit = -1;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
      if (scale > 0) {
        fraction_ns += (text[i] - '0') * scale;
        scale /= 10;
      } else if (round_digit < 0) {
        round_digit = text[i] - '0';
      }
      any_digit = true;
      ++i;
    }
    if (round_digit >= 5)
      ++fraction_ns;
  }
  if (!any_digit || i != text.size())
    return false;
  // seconds <= kMaxSeconds, so seconds * kNsPerS does not overflow; the fraction might still.
  if (fraction_ns > std::numeric_limits<int64_t>::max() - seconds * kNsPerS)
    return false;
  *t_ns = seconds * kNsPerS + fraction_ns;
  return true;
}

std::vector<StampedPose> ReadTumTrajectory(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  std::vector<StampedPose> poses;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#')
      continue;
    const std::string at = path + ":" + std::to_string(line_number) + ": ";
    std::istringstream words(line);
    std::string stamp;
    double v[7];
    words >> stamp;
    for (double& x : v) words >> x;
    std::string extra;
    if (!words || (words >> extra)) {
      throw std::runtime_error(at + "expected 'timestamp tx ty tz qx qy qz qw'");
    }
    StampedPose pose;
    if (!ParseSecondsToNs(stamp, &pose.t_ns)) {
      throw std::runtime_error(at + "bad timestamp '" + stamp +
                               "' (seconds >= 0, at most 9223372036.854775807)");
    }
    for (double x : v) {
      if (!std::isfinite(x))
        throw std::runtime_error(at + "non-finite value");
    }
    Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (q.norm() < 1e-6)
      throw std::runtime_error(at + "zero quaternion");
    q.normalize();
    pose.T_M_C = Pose3(Eigen::Vector3d(v[0], v[1], v[2]), q);
    if (!poses.empty() && pose.t_ns <= poses.back().t_ns) {
      throw std::runtime_error(at + "timestamp " + stamp + " is not after the previous one");
    }
    poses.push_back(pose);
  }
  return poses;
}

}  // namespace mbfuse
