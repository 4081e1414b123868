// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "mbfuse/common/random.h"

namespace mbfuse {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kEyeHeight = 1.4;

/// Cubic Hermite interpolation of key values with Catmull-Rom tangents (zero at the ends).
template <typename Value, typename Get>
Value InterpolateKeys(const std::vector<PathKey>& keys, double t, Get get) {
  if (t <= keys.front().t_s)
    return get(keys.front());
  if (t >= keys.back().t_s)
    return get(keys.back());
  size_t i = 0;
  while (keys[i + 1].t_s < t) ++i;
  auto tangent = [&](size_t k) -> Value {
    if (k == 0 || k + 1 >= keys.size())
      return get(keys[k]) * 0.0;
    return (get(keys[k + 1]) - get(keys[k - 1])) / (keys[k + 1].t_s - keys[k - 1].t_s);
  };
  const double h = keys[i + 1].t_s - keys[i].t_s;
  const double s = (t - keys[i].t_s) / h;
  const double s2 = s * s;
  const double s3 = s2 * s;
  return get(keys[i]) * (2 * s3 - 3 * s2 + 1) + tangent(i) * (h * (s3 - 2 * s2 + s)) +
         get(keys[i + 1]) * (-2 * s3 + 3 * s2) + tangent(i + 1) * (h * (s3 - s2));
}

/// Smooth pseudo-random shake: a sum of three sinusoids with seeded phases, in [-1, 1].
double Shake(double t, uint64_t seed, int channel) {
  SplitMix64 rng(MixBits(seed * 7919 + static_cast<uint64_t>(channel)));
  double sum = 0.0;
  const double frequencies[3] = {0.37, 0.91, 1.73};
  for (double f : frequencies) sum += std::sin(2.0 * M_PI * (f * t + rng.Uniform()));
  return sum / 3.0;
}

PathKey Key(double t, double x, double y, double yaw, double pitch, double z = kEyeHeight) {
  return {t, Eigen::Vector3d(x, y, z), yaw, pitch};
}

/// Keys along a polyline at constant speed, heading along each leg and turning at the corners.
void AddWalk(const std::vector<Eigen::Vector2d>& points,
             double speed,
             double pitch,
             double yaw_offset,
             std::vector<PathKey>* keys) {
  double t = keys->empty() ? 0.0 : keys->back().t_s;
  for (size_t i = 1; i < points.size(); ++i) {
    const Eigen::Vector2d leg = points[i] - points[i - 1];
    double yaw = std::atan2(leg.y(), leg.x()) / kDegToRad + yaw_offset;
    // Keep yaw continuous (no 360 degree wrap) so the interpolation turns the short way.
    if (!keys->empty()) {
      while (yaw - keys->back().yaw_deg > 180.0) yaw -= 360.0;
      while (yaw - keys->back().yaw_deg < -180.0) yaw += 360.0;
    }
    t += leg.norm() / speed;
    keys->push_back(Key(t, points[i].x(), points[i].y(), yaw, pitch));
  }
}

}  // namespace

Eigen::Quaterniond LookRotation(double yaw_deg, double pitch_deg, double roll_deg) {
  // Camera axes in a frame that looks along +x with z up: x_C = -y, y_C = -z, z_C = +x.
  Eigen::Matrix3d R_base;
  R_base << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::AngleAxisd yaw(yaw_deg * kDegToRad, Eigen::Vector3d::UnitZ());
  const Eigen::AngleAxisd pitch(-pitch_deg * kDegToRad, Eigen::Vector3d::UnitY());
  const Eigen::AngleAxisd roll(roll_deg * kDegToRad, Eigen::Vector3d::UnitX());
  return Eigen::Quaterniond(yaw * pitch * roll * Eigen::Quaterniond(R_base)).normalized();
}

std::vector<std::string> ScenarioNames() {
  return {"door_sweep", "hallway", "fast_turn", "blank_wall", "loop"};
}

Scenario MakeScenario(const std::string& name, const Building& building) {
  const BuildingOptions& o = building.options;
  const double L = o.length_m;
  const double W = o.width_m;
  const double c = 0.5 * o.corridor_width_m;  // Corridor centre line offset.
  Scenario s;
  s.name = name;
  if (name == "door_sweep") {
    // The paper's first experiment: facing door 0 (end of the south corridor, 4 m away), turn left
    // until it has left the view, come back, then the same to the right.
    s.description = "facing a door, turn left until it leaves the view and back, then right";
    s.init_door = 0;
    const double x = L - 4.0;
    const double pitch = -8.0;
    s.keys = {Key(0, x, c, 0, pitch),
              Key(2, x, c, 0, pitch),
              Key(5.5, x, c, 75, pitch),
              Key(7.5, x, c, 75, pitch),
              Key(11, x, c, 0, pitch),
              Key(13, x, c, 0, pitch),
              Key(16.5, x, c, -75, pitch),
              Key(18.5, x, c, -75, pitch),
              Key(22, x, c, 0, pitch),
              Key(24, x, c, 0, pitch)};
  } else if (name == "hallway") {
    // The second experiment: walk down the south corridor past three doors on its outer wall,
    // looking half towards them.
    s.description = "walk down a corridor past three doors";
    s.init_door = 2;  // The first of the three (x = 5 on the south outer wall).
    const double speed = 0.8;
    const double x0 = 2.0;
    const double x1 = 17.0;
    const int n = 8;
    for (int i = 0; i <= n; ++i) {
      const double x = x0 + (x1 - x0) * i / n;
      const double yaw = -30.0 + 10.0 * std::sin(i * 1.3);
      s.keys.push_back(Key((x - x0) / speed, x, c + 0.2 + 0.1 * std::cos(i * 0.9), yaw, -8.0));
    }
    s.keys.insert(s.keys.begin(), Key(0, x0, c + 0.3, -30, -8));
    for (size_t i = 1; i < s.keys.size(); ++i) s.keys[i].t_s += 1.0;  // 1 s at rest first.
  } else if (name == "fast_turn") {
    s.description = "rapid rotations (up to ~200 deg/s) near the end of the south corridor";
    s.init_door = 0;
    const double x = L - 3.5;
    s.keys = {Key(0, x, c, 0, -8), Key(1, x, c, 0, -8)};
    const double yaws[] = {60, -50, 70, -70, 40, -60, 80, 0, -80, 30, 0};
    const double pitches[] = {5, -20, 0, -15, 10, -5, -20, 0, 5, -10, -8};
    double t = 1.0;
    for (int i = 0; i < 11; ++i) {
      t += 0.7 + 0.15 * (i % 3);
      s.keys.push_back(Key(t, x - 0.15 * (i % 4), c + 0.1 * ((i % 3) - 1), yaws[i], pitches[i]));
    }
    s.keys.push_back(Key(t + 1.0, x, c, 0, -8));
  } else if (name == "blank_wall") {
    // Start at a door, then turn into the plain west corridor and move along its blank wall.
    s.description = "a feature-poor stretch: side-step along a plain wall, 1.2 m away";
    s.init_door = 2;  // The door on the south outer wall at x = 5.
    s.keys = {Key(0, 2.0, c + 0.3, -30, -8),
              Key(1.5, 2.0, c + 0.3, -30, -8),
              Key(4.5, 1.6, c + 0.8, -180, 0),
              Key(6.5, c, 3.0, -180, 0),
              Key(17.5, c, W - 3.0, -180, 0),
              Key(19.0, c, W - 3.0, -180, 0)};
  } else if (name == "loop") {
    s.description = "a loop through the four corridors (the west one is feature-poor)";
    s.init_door = 2;
    s.keys = {Key(0, 2.0, c + 0.3, -30, -8), Key(1.5, 2.0, c + 0.3, -30, -8)};
    const std::vector<Eigen::Vector2d> corners = {{2.0, c + 0.3},
                                                  {L - c - 0.6, c},
                                                  {L - c, c + 0.6},
                                                  {L - c, W - c - 0.6},
                                                  {L - c - 0.6, W - c},
                                                  {c + 0.6, W - c},
                                                  {c, W - c - 0.6},
                                                  {c, c + 0.6},
                                                  {c + 0.6, c},
                                                  {2.4, c}};
    AddWalk(corners, 1.5, -5.0, 0.0, &s.keys);
    s.keys.push_back(s.keys.back());
    s.keys.back().t_s += 1.0;
  } else {
    std::string known;
    for (const std::string& n : ScenarioNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown scenario '" + name + "' (known: " + known + ")");
  }
  return s;
}

Pose3 ScenarioPose(const Scenario& scenario, double t_s, uint64_t seed) {
  const auto& keys = scenario.keys;
  const Eigen::Vector3d position =
      InterpolateKeys<Eigen::Vector3d>(keys, t_s, [](const PathKey& k) { return k.position; });
  const double yaw = InterpolateKeys<double>(keys, t_s, [](const PathKey& k) { return k.yaw_deg; });
  const double pitch =
      InterpolateKeys<double>(keys, t_s, [](const PathKey& k) { return k.pitch_deg; });
  const Eigen::Vector3d shake(Shake(t_s, seed, 0), Shake(t_s, seed, 1), Shake(t_s, seed, 2));
  const double a = scenario.shake_deg;
  return Pose3(
      position + scenario.shake_m * shake,
      LookRotation(
          yaw + a * Shake(t_s, seed, 3), pitch + a * Shake(t_s, seed, 4), a * Shake(t_s, seed, 5)));
}

}  // namespace mbfuse
