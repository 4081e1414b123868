// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_bench's SVG plots: round ticks, the legend beside the data, the floor plan underneath.
#include "plots.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

TEST(Plots, TicksAreRoundNumbers) {
  EXPECT_EQ(RoundTicks(0.0, 0.1155, 5), (std::vector<double>{0.0, 0.02, 0.04, 0.06, 0.08, 0.1}));
  const std::vector<double> ticks = RoundTicks(-3.7, 12.2, 6);
  ASSERT_FALSE(ticks.empty());
  const double step = ticks[1] - ticks[0];
  EXPECT_DOUBLE_EQ(step, 2.0);
  EXPECT_DOUBLE_EQ(ticks.front(), -2.0);
  EXPECT_DOUBLE_EQ(ticks.back(), 12.0);
  for (const double t : RoundTicks(0.0013, 0.0071, 5)) {
    const double in_steps = t / 0.001;
    EXPECT_NEAR(in_steps, std::round(in_steps), 1e-9) << t;
  }
  EXPECT_EQ(RoundTicks(1.0, 1.0, 5).size(), 1u);  // An empty range: no loop, one label.
}

std::vector<double> Numbers(const std::string& svg, const std::string& pattern) {
  std::vector<double> values;
  const std::regex re(pattern);
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator();
       ++it) {
    values.push_back(std::stod((*it)[1]));
  }
  return values;
}

TEST(Plots, TopDownDrawsTheFloorPlanUnderTheTrajectoriesAndTheLegendBesideThem) {
  const testing::TempDir dir;
  std::vector<StampedPose> truth;
  for (int k = 0; k < 50; ++k) {
    StampedPose p;
    p.t_ns = k * 33'000'000;
    p.T_M_C = Pose3(Eigen::Vector3d(0.1 * k, 0.5, 1.4), Eigen::Quaterniond::Identity());
    truth.push_back(p);
  }
  const std::vector<std::array<Eigen::Vector3d, 2>> plan = {
      {Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(6, -1, 0)},
      {Eigen::Vector3d(-1, 2, 0), Eigen::Vector3d(6, 2, 0)}};
  const std::string path = dir / "top.svg";
  WriteTopDownSvg(path, "test", truth, {{"smoothing", truth}}, plan);
  std::ostringstream text;
  text << std::ifstream(path).rdbuf();
  const std::string svg = text.str();
  // The floor plan's two lines come before (under) the trajectories.
  const std::size_t first_plan = svg.find("stroke='#bbb'");
  ASSERT_NE(first_plan, std::string::npos);
  EXPECT_LT(first_plan, svg.find("<polyline"));
  // The plot's frame ends where the legend's column begins.
  const double plot_right = Numbers(svg, "<rect x='60' y='60' width='([0-9.]+)'")[0] + 60;
  for (const double x : Numbers(svg, "<text x='([0-9.]+)' y='[0-9.]+'>(?:ground truth|smoothing)"))
    EXPECT_GT(x, plot_right);
  // Every trajectory point lies inside the plot.
  for (const double x : Numbers(svg, "([0-9.]+),[0-9.]+ ")) EXPECT_LT(x, plot_right);
}

}  // namespace
}  // namespace mbfuse
