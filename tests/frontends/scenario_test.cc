// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/sim/scenario.h"

#include <cmath>

#include <gtest/gtest.h>

#include "mbfuse/sim/sequence_generator.h"

namespace mbfuse {
namespace {

TEST(ScenarioTest, EveryScenarioStaysInTheCorridorAndStartsWithItsDoorInView) {
  const Building building = MakeBuilding();
  const PinholeCamera camera = KinectCamera();
  for (const std::string& name : ScenarioNames()) {
    SCOPED_TRACE(name);
    const Scenario scenario = MakeScenario(name, building);
    EXPECT_GE(scenario.duration_s(), 10.0);
    EXPECT_LE(scenario.duration_s(), 40.0);
    for (double t = 0.0; t <= scenario.duration_s(); t += 0.05) {
      const Pose3 pose = ScenarioPose(scenario, t, 7);
      ASSERT_TRUE(building.InCorridor(pose.translation(), 0.3)) << "t = " << t;
    }
    EXPECT_NO_THROW(DoorCornersInImage(
        building, building.doors.at(scenario.init_door), ScenarioPose(scenario, 0.0, 7), camera));
  }
}

TEST(ScenarioTest, UnknownScenarioNamesTheKnownOnes) {
  try {
    MakeScenario("moon", MakeBuilding());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hallway"), std::string::npos);
  }
}

TEST(ScenarioTest, LookRotationIsTheOpticalConvention) {
  // Yaw 0 looks east (+x): the optical axis z_C is +x, image right x_C is south (-y), down is -z.
  const Eigen::Matrix3d R = LookRotation(0.0, 0.0).toRotationMatrix();
  EXPECT_TRUE(R.col(2).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(R.col(0).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(R.col(1).isApprox(-Eigen::Vector3d::UnitZ()));
  // Positive pitch looks up.
  EXPECT_GT(LookRotation(0.0, 20.0).toRotationMatrix().col(2).z(), 0.3);
}

TEST(ScenarioTest, FastTurnIsFastAndDoorSweepLosesTheDoor) {
  const Building building = MakeBuilding();
  const Scenario fast = MakeScenario("fast_turn", building);
  double max_rate = 0.0;
  for (double t = 0.0; t < fast.duration_s(); t += 0.02) {
    const Eigen::Quaterniond a = ScenarioPose(fast, t, 1).rotation();
    const Eigen::Quaterniond b = ScenarioPose(fast, t + 0.02, 1).rotation();
    max_rate = std::max(max_rate, a.angularDistance(b) / 0.02 * 180.0 / M_PI);
  }
  EXPECT_GT(max_rate, 120.0);
  // door_sweep: at the ends of both sweeps, no corner of door 0 is in view.
  const Scenario sweep = MakeScenario("door_sweep", building);
  for (double t : {6.5, 17.5}) {
    EXPECT_THROW(
        DoorCornersInImage(building, building.doors[0], ScenarioPose(sweep, t, 1), KinectCamera()),
        std::logic_error);
  }
}

}  // namespace
}  // namespace mbfuse

namespace mbfuse {
namespace {

TEST(KidnapCutTest, FramesFromTheCutShowTheScenarioFromTheResumeTime) {
  GeneratorOptions options;
  options.cut_at_s = 8.0;
  options.resume_at_s = 22.0;
  EXPECT_EQ(ScenarioTime(options, 0.0), 0.0);
  EXPECT_EQ(ScenarioTime(options, 7.999), 7.999);
  EXPECT_DOUBLE_EQ(ScenarioTime(options, 8.0), 22.0);
  EXPECT_DOUBLE_EQ(ScenarioTime(options, 10.5), 24.5);
  options.cut_at_s = 0.0;  // No cut.
  EXPECT_EQ(ScenarioTime(options, 10.5), 10.5);
}

TEST(KidnapCutTest, ACutOutsideTheScenarioIsRefusedWithTheReason) {
  GeneratorOptions options;
  options.scenario = "hallway";
  options.frames = 2;
  options.cut_at_s = 100.0;  // hallway lasts about 20 s.
  try {
    GenerateSequence(options, ::testing::TempDir() + "/never_written");
    FAIL() << "a cut after the end was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hallway"), std::string::npos) << e.what();
  }
  options.cut_at_s = 5.0;
  options.resume_at_s = -1.0;
  EXPECT_THROW(GenerateSequence(options, ::testing::TempDir() + "/never_written"),
               std::invalid_argument);
}

}  // namespace
}  // namespace mbfuse
