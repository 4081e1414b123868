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

#include "testing/polygon_faces.h"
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
  const std::vector<FloorPlanLayer> plan = {
      {"walls",
       {{Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(6, -1, 0)},
        {Eigen::Vector3d(-1, 2, 0), Eigen::Vector3d(6, 2, 0)}},
       true}};
  const std::string path = dir / "top.svg";
  WriteTopDownSvg(path, "test", truth, {{"smoothing", truth}}, plan);
  std::ostringstream text;
  text << std::ifstream(path).rdbuf();
  const std::string svg = text.str();
  // The floor plan's two lines come before (under) the trajectories.
  const std::size_t first_plan = svg.find("stroke='#999'");
  ASSERT_NE(first_plan, std::string::npos);
  EXPECT_LT(first_plan, svg.find("<polyline"));
  // The plot's frame ends where the legend's column begins.
  const double plot_right = Numbers(svg, "<rect x='60' y='60' width='([0-9.]+)'")[0] + 60;
  for (const double x : Numbers(
           svg,
           "<text x='([0-9.]+)' y='[0-9.]+'(?: font-size='10')?>(?:ground truth|smoothing|walls)"))
    EXPECT_GT(x, plot_right);
  // Every trajectory point lies inside the plot.
  for (const double x : Numbers(svg, "([0-9.]+),[0-9.]+ ")) EXPECT_LT(x, plot_right);
}

using testing::AddWalls;

std::vector<StampedPose> WalkAtHeight(double z, int frames = 11) {
  std::vector<StampedPose> walk;
  for (int k = 0; k < frames; ++k)
    walk.push_back({k * 33'000'000,
                    Pose3(Eigen::Vector3d(0.5 + 0.1 * k, 0.5, z), Eigen::Quaterniond::Identity())});
  return walk;
}

TEST(FloorPlan, EachStoreyIsCutAboveItsFloorAndTheOneWalkedOnIsMarked) {
  // Two storeys of different plans: 4 m x 3 m below, 6 m x 3 m above, 3 m apart.
  PolygonModel building;
  AddWalls({0, 0, 0}, {4, 3, 2.8}, &building);
  AddWalls({0, 0, 3}, {6, 3, 5.8}, &building);
  const std::vector<Storey> storeys = {{"ground & hall", 0.0}, {"first", 3.0}};
  const std::vector<FloorPlanLayer> plan = FloorPlan(building, storeys, WalkAtHeight(4.5));
  ASSERT_EQ(plan.size(), 2u);
  EXPECT_EQ(plan[0].name, "ground & hall, cut at 1.20 m");
  EXPECT_EQ(plan[1].name, "first, cut at 4.20 m");
  EXPECT_FALSE(plan[0].walked);
  EXPECT_TRUE(plan[1].walked);
  ASSERT_EQ(plan[0].lines.size(), 4u);
  ASSERT_EQ(plan[1].lines.size(), 4u);
  for (const auto& [a, b] : plan[1].lines) {
    EXPECT_DOUBLE_EQ(a.z(), 4.2);
    EXPECT_LE(std::max(a.x(), b.x()), 6.0);
  }
  double widest = 0;
  for (const auto& [a, b] : plan[1].lines) widest = std::max(widest, std::max(a.x(), b.x()));
  EXPECT_DOUBLE_EQ(widest, 6.0);  // The upper plan, not the lower one.
  // In the SVG: the name escaped, the storey walked on drawn over (after) the other.
  const testing::TempDir dir;
  const std::string path = dir / "plan.svg";
  WriteTopDownSvg(path, "two storeys", WalkAtHeight(4.5), {}, plan);
  std::ostringstream text;
  text << std::ifstream(path).rdbuf();
  const std::string svg = text.str();
  EXPECT_NE(svg.find("ground &amp; hall"), std::string::npos);
  EXPECT_LT(svg.find("stroke-dasharray"), svg.find("stroke='#999'"));
}

TEST(FloorPlan, WithoutStoreysTheModelIsCutAtTheWalksHeightAndFromAboveWhenThatCutsNothing) {
  PolygonModel room;
  AddWalls({0, 0, 0}, {4, 3, 2.5}, &room);
  const std::vector<FloorPlanLayer> cut = FloorPlan(room, {}, WalkAtHeight(1.4));
  ASSERT_EQ(cut.size(), 1u);
  EXPECT_EQ(cut[0].name, "model cut at 1.40 m");
  EXPECT_EQ(cut[0].lines.size(), 4u);
  // An object on a table, the camera above it: its edges from above.
  PolygonModel box;
  AddWalls({0, 0, 0.7}, {0.3, 0.2, 0.9}, &box);
  const std::vector<FloorPlanLayer> above = FloorPlan(box, {}, WalkAtHeight(1.4));
  ASSERT_EQ(above.size(), 1u);
  EXPECT_EQ(above[0].name, "model from above");
  EXPECT_EQ(above[0].lines.size(), box.EdgeSegments().size());
  EXPECT_TRUE(FloorPlan(room, {}, {}).empty());  // No ground truth: no plot to put it under.
}

}  // namespace
}  // namespace mbfuse
