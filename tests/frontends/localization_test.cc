// SPDX-License-Identifier: BSD-3-Clause
// Finding the camera in the building from what it sees: the planes, the candidates, the scoring.
#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "mbfuse/estimator/chi_squared.h"
#include "mbfuse/localization/localizer.h"
#include "testing/rendered_scene.h"

namespace mbfuse {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Place {
  const char* name;
  Pose3 T_M_C;
};

/// Places around the building (x east, y north; the south corridor is y in [0, 2.4]).
std::vector<Place> Places() {
  return {{"hallway start", Pose3(Eigen::Vector3d(2.0, 1.5, 1.4), LookRotation(-30, -8))},
          {"door_sweep start", Pose3(Eigen::Vector3d(16.0, 1.2, 1.4), LookRotation(0, -8))},
          {"east corridor", Pose3(Eigen::Vector3d(18.8, 5.0, 1.3), LookRotation(80, -5, 2))},
          {"north corridor", Pose3(Eigen::Vector3d(12.0, 10.9, 1.5), LookRotation(200, -10))}};
}

double PositionError(const Pose3& a, const Pose3& b) {
  return (a.translation() - b.translation()).norm();
}
double AngleError(const Pose3& a, const Pose3& b) {
  return a.rotation().angularDistance(b.rotation());
}

class LocalizationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new testing::RenderedScene();
    surface_ = new ModelSurface(scene_->building().wireframe);
  }
  static void TearDownTestSuite() {
    delete surface_;
    delete scene_;
  }
  static testing::RenderedScene* scene_;
  static ModelSurface* surface_;
};
testing::RenderedScene* LocalizationTest::scene_ = nullptr;
ModelSurface* LocalizationTest::surface_ = nullptr;

TEST_F(LocalizationTest, FloorGivesHeightRollAndPitch) {
  for (const Place& place : Places()) {
    SCOPED_TRACE(place.name);
    const RgbdFrame frame = scene_->Frame(place.T_M_C, 0);
    const ScenePlanes planes = FindScenePlanes(frame.depth_m, frame.camera, ScenePlaneOptions{});
    ASSERT_TRUE(planes.floor);
    const Eigen::Vector3d true_up_C = place.T_M_C.rotation().conjugate() * Eigen::Vector3d::UnitZ();
    EXPECT_LT(std::acos(std::min(1.0, planes.up_C.dot(true_up_C))), 1.0 * kDeg);
    EXPECT_NEAR(planes.height_m, place.T_M_C.translation().z(), 0.05);
    ASSERT_FALSE(planes.walls.empty());
    for (const WallPlane& wall : planes.walls) {
      EXPECT_LT(std::abs(wall.normal_C.dot(planes.up_C)), 1e-9);  // Vertical by construction.
      EXPECT_GT(wall.distance_m, 0.1);
    }
  }
}

TEST_F(LocalizationTest, CandidatesIncludeTheTruePose) {
  const ModelLayout layout = AnalyseModel(scene_->building().wireframe);
  EXPECT_EQ(layout.floor_heights.size(), 1u);
  const CandidateOptions options;
  for (const Place& place : Places()) {
    SCOPED_TRACE(place.name);
    const RgbdFrame frame = scene_->Frame(place.T_M_C, 0);
    const ScenePlanes planes = FindScenePlanes(frame.depth_m, frame.camera, ScenePlaneOptions{});
    const std::vector<PoseCandidate> candidates = GenerateCandidates(planes, layout, options);
    double nearest = INFINITY, nearest_angle = INFINITY;
    for (const PoseCandidate& c : candidates) {
      if (PositionError(c.T_M_C, place.T_M_C) < nearest) {
        nearest = PositionError(c.T_M_C, place.T_M_C);
        nearest_angle = AngleError(c.T_M_C, place.T_M_C);
      }
    }
    EXPECT_LT(nearest, 0.5 * options.along_step_m + 0.05);
    EXPECT_LT(nearest_angle, 1.5 * kDeg);
  }
}

TEST_F(LocalizationTest, CandidatesComeOnlyFromTheStoreysWhoseWallsTheCameraIsBeside) {
  // The building and a copy of it one storey up: each storey's walls give candidates at its own
  // eye height only (matched from the other floor, they would repeat or float), so twice as many
  // as in one storey, not four times.
  const PolygonModel& one = scene_->building().wireframe;
  const PolygonModel two = TiledModel(one, 1, 2, 1.0, 0.0);
  const ModelLayout layout_one = AnalyseModel(one), layout_two = AnalyseModel(two);
  ASSERT_EQ(layout_two.floor_heights.size(), 2u);
  const double storey = layout_two.floor_heights[1] - layout_two.floor_heights[0];
  const Place place = Places().front();
  const RgbdFrame frame = scene_->Frame(place.T_M_C, 0);
  const ScenePlanes planes = FindScenePlanes(frame.depth_m, frame.camera, ScenePlaneOptions{});
  const std::vector<PoseCandidate> below = GenerateCandidates(planes, layout_one, {});
  const std::vector<PoseCandidate> both = GenerateCandidates(planes, layout_two, {});
  ASSERT_FALSE(below.empty());
  ASSERT_EQ(both.size(), 2 * below.size());
  size_t upstairs = 0;
  for (const PoseCandidate& c : both) {
    const double z = c.T_M_C.translation().z();
    const bool up = z > storey;
    upstairs += up;
    EXPECT_NEAR(z - (up ? storey : 0.0), planes.height_m + layout_one.floor_heights[0], 1e-9);
  }
  EXPECT_EQ(upstairs, below.size());
}

/// Steps a localizer over `frames` frames of a camera standing at T_M_C (fresh noise each frame).
LocalizationStep Follow(Localizer* localizer,
                        const testing::RenderedScene& scene,
                        const Pose3& T_M_C,
                        int frames) {
  LocalizationStep step;
  for (int i = 0; i < frames; ++i)
    step = localizer->Step(scene.Frame(T_M_C, i * 33'333'333LL), Pose3());
  return step;
}

TEST_F(LocalizationTest, RanksTheTruePoseFirstAndFindsItWhereTheViewIsUnambiguous) {
  int found = 0;
  for (const Place& place : Places()) {
    SCOPED_TRACE(place.name);
    Localizer localizer(
        scene_->building().wireframe, *surface_, KinectCamera(), LocalizerOptions{});
    const LocalizationStep step = Follow(&localizer, *scene_, place.T_M_C, 14);
    ASSERT_FALSE(localizer.hypotheses().empty());
    const Hypothesis& best = localizer.hypotheses().front();
    EXPECT_LT(PositionError(best.T_M_C, place.T_M_C), 0.05);
    EXPECT_LT(AngleError(best.T_M_C, place.T_M_C), 2.0 * kDeg);
    // Others fit too (the building repeats itself), but less well.
    EXPECT_GT(localizer.hypotheses().size(), 1u);
    if (step.state == LocalizationState::kFound) {
      ++found;
      ASSERT_TRUE(step.winner);
      EXPECT_LT(PositionError(*step.winner, place.T_M_C), 0.05);
      // Without the frame's depth, the winner holds the weak priors and the resolution only; the
      // depth makes it surer in what it observes, never less sure anywhere.
      const Matrix6d without_depth = localizer.WinnerCovarianceWithoutDepth();
      Vector6d variances;  // LocalizerOptions' 1 m and 0.2 rad, plus 3 cm and 0.015 rad.
      variances << Eigen::Vector3d::Constant(1.0 + 0.03 * 0.03),
          Eigen::Vector3d::Constant(0.04 + 0.015 * 0.015);
      EXPECT_LT((without_depth - Matrix6d(variances.asDiagonal())).norm(), 1e-12);
      const Eigen::SelfAdjointEigenSolver<Matrix6d> gained(without_depth - step.winner_covariance);
      EXPECT_GT(gained.eigenvalues().minCoeff(), -1e-12);
      EXPECT_GT(gained.eigenvalues().maxCoeff(), 0.5);  // Some direction from 1 m to centimetres.
    }
  }
  // Three of the four views decide within 14 frames of a camera standing still (measured); the
  // door_sweep start's margin (0.047) is just under decide_margin, so it stays ambiguous.
  EXPECT_GE(found, 3);
}

TEST_F(LocalizationTest, ASearchSpreadOverFramesFindsWhatOneFrameFindsLater) {
  // The hallway's start, where the search decides (above). With budgets this small, the search's
  // cuts take many frames; no winner comes while they run, and the one that comes is as good.
  const Place place = Places().front();
  LocalizerOptions small = LocalizerOptions{};
  small.coarse_checks_per_frame = 100;
  small.edge_faces_per_frame = 2000;
  const auto frames_to_decide = [&](const LocalizerOptions& options, Pose3* winner) {
    Localizer localizer(scene_->building().wireframe, *surface_, KinectCamera(), options);
    for (int i = 0; i < 80; ++i) {
      const LocalizationStep step =
          localizer.Step(scene_->Frame(place.T_M_C, i * 33'333'333LL), Pose3());
      EXPECT_EQ(step.searched, i == 0) << i;  // One search, however many frames it takes.
      if (step.winner) {
        *winner = *step.winner;
        return i + 1;
      }
    }
    return -1;
  };
  Pose3 whole, spread;
  const int at_once = frames_to_decide(LocalizerOptions{}, &whole);
  const int over_frames = frames_to_decide(small, &spread);
  ASSERT_GT(at_once, 0);
  ASSERT_GT(over_frames, 0);
  // 800 candidates at 100 a frame, then the edge ranking at 2,000 faces (87 candidates) a frame.
  EXPECT_GE(over_frames, at_once + 10);
  EXPECT_LT(PositionError(spread, place.T_M_C), 0.05);
  EXPECT_LT(AngleError(spread, place.T_M_C), 2.0 * kDeg);
  EXPECT_LT(PositionError(spread, whole), 0.02);
}

TEST_F(LocalizationTest, ReportsAmbiguityBetweenIdenticalDoorsInsteadOfPicking) {
  // Squarely in front of the middle of three identical doors on the south corridor's outer wall,
  // from across the corridor (2.2 m), looking down enough to see the floor: the same view as in
  // front of the doors at x = 5 and 14 (and others).
  const Pose3 T_M_C(Eigen::Vector3d(9.5, 2.2, 1.4), LookRotation(-90, -20));
  Localizer localizer(scene_->building().wireframe, *surface_, KinectCamera(), LocalizerOptions{});
  const LocalizationStep step = Follow(&localizer, *scene_, T_M_C, 40);
  EXPECT_EQ(step.state, LocalizationState::kAmbiguous);
  EXPECT_FALSE(step.winner);
  EXPECT_GE(step.hypotheses, 2);
  // The true pose is among those it keeps.
  bool kept = false;
  for (const Hypothesis& h : localizer.hypotheses())
    kept |= PositionError(h.T_M_C, T_M_C) < 0.05 && AngleError(h.T_M_C, T_M_C) < 2.0 * kDeg;
  EXPECT_TRUE(kept);
}

TEST_F(LocalizationTest, SearchesWithinTheRegionAndWidensItWhenNothingFits) {
  const Place place = Places()[0];
  {
    // Around the true pose: found, inside the region.
    Localizer localizer(
        scene_->building().wireframe, *surface_, KinectCamera(), LocalizerOptions{});
    SearchRegion region;
    region.predicted_T_M_C =
        Pose3(place.T_M_C.translation() + Eigen::Vector3d(0.3, 0.2, 0.0),
              Eigen::Quaterniond(Eigen::AngleAxisd(5.0 * kDeg, Eigen::Vector3d::UnitZ())) *
                  place.T_M_C.rotation());
    region.radius_m = 1.0;
    region.yaw_tolerance_rad = 15.0 * kDeg;
    localizer.Start(region);
    const LocalizationStep step = Follow(&localizer, *scene_, place.T_M_C, 20);
    ASSERT_EQ(step.state, LocalizationState::kFound);
    EXPECT_LT(PositionError(*step.winner, place.T_M_C), 0.05);
    EXPECT_TRUE(region.Contains(*step.winner));
  }
  {
    // Far from it (the north corridor, facing the other way): nothing fits, so the region grows
    // until it holds the true pose.
    Localizer localizer(
        scene_->building().wireframe, *surface_, KinectCamera(), LocalizerOptions{});
    SearchRegion region;
    region.predicted_T_M_C = Pose3(Eigen::Vector3d(12.0, 10.8, 1.4), LookRotation(150, -8));
    region.radius_m = 0.5;
    region.yaw_tolerance_rad = 10.0 * kDeg;
    localizer.Start(region);
    bool widened = false;
    LocalizationStep step;
    for (int i = 0; i < 40 && step.state != LocalizationState::kFound; ++i) {
      step = localizer.Step(scene_->Frame(place.T_M_C, i * 33'333'333LL), Pose3());
      widened |= step.widened;
    }
    EXPECT_TRUE(widened);
    ASSERT_EQ(step.state, LocalizationState::kFound);
    EXPECT_LT(PositionError(*step.winner, place.T_M_C), 0.05);
  }
}

TEST_F(LocalizationTest, FollowsTheCameraWithItsMotion) {
  // Walking down the hallway: each hypothesis moves with the odometry's motion (here exact).
  Localizer localizer(scene_->building().wireframe, *surface_, KinectCamera(), LocalizerOptions{});
  Pose3 previous;
  LocalizationStep step;
  // 30 frames: the search every 15 frames adds candidates, and no decision is made while they wait.
  for (int i = 0; i < 30; ++i) {
    const Pose3 T(Eigen::Vector3d(2.0 + 0.03 * i, 1.5, 1.4), LookRotation(-30 + 0.5 * i, -8));
    const std::optional<Pose3> motion =
        i == 0 ? std::nullopt : std::optional<Pose3>(previous.Inverse() * T);
    step = localizer.Step(scene_->Frame(T, i * 33'333'333LL), motion);
    previous = T;
  }
  ASSERT_EQ(step.state, LocalizationState::kFound);
  EXPECT_LT(PositionError(*step.winner, previous), 0.05);
  EXPECT_LT(AngleError(*step.winner, previous), 2.0 * kDeg);
}

TEST_F(LocalizationTest, AFrameWithoutDepthIsNoDecisionNotAnError) {
  Localizer localizer(scene_->building().wireframe, *surface_, KinectCamera(), LocalizerOptions{});
  RgbdFrame frame = scene_->Frame(Places()[0].T_M_C, 0);
  frame.depth_m = cv::Mat();
  LocalizationStep step;
  EXPECT_NO_THROW(step = localizer.Step(frame, std::nullopt));
  EXPECT_EQ(step.state, LocalizationState::kSearching);
  EXPECT_FALSE(step.why.empty());
  // Depth that sees nothing (a covered sensor): no floor, no decision.
  frame = scene_->Frame(Places()[0].T_M_C, 0);
  frame.depth_m.setTo(0.0f);
  step = localizer.Step(frame, std::nullopt);
  EXPECT_EQ(step.state, LocalizationState::kSearching);
  EXPECT_EQ(step.hypotheses, 0);
}

TEST(ModelLayoutTest, AModelWithoutFloorOrWallsIsRefused) {
  PolygonModel box;  // A single vertical face: no floor.
  box.points = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}};
  box.faces.push_back({{0, 1, 2, 3}, "wall"});
  EXPECT_THROW(AnalyseModel(box), std::invalid_argument);
  PolygonModel floor;  // A single floor: no wall.
  floor.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  floor.faces.push_back({{0, 1, 2, 3}, "floor"});
  EXPECT_THROW(AnalyseModel(floor), std::invalid_argument);
}

TEST(KidnapTest, AJumpBeyondTheCovarianceIsAKidnapAndASmallCorrectionIsNot) {
  const Pose3 estimate(Eigen::Vector3d(5, 1.2, 1.4), LookRotation(-30, -8));
  Vector6d sigmas;
  sigmas << 0.1, 0.1, 0.05, 0.02, 0.02, 0.02;  // Metres, radians.
  const Matrix6d covariance = sigmas.cwiseAbs2().asDiagonal();
  // What the pipeline compares with: the search's resolution (Localizer::ResolutionCovariance).
  const Matrix6d found_covariance =
      (Vector6d() << Eigen::Vector3d::Constant(0.03), Eigen::Vector3d::Constant(0.015))
          .finished()
          .cwiseAbs2()
          .asDiagonal();
  auto moved = [&](const Vector6d& delta) { return PosePlus(estimate, delta); };
  // 15 cm along x: 1.4 sigma. Not a kidnap.
  EXPECT_FALSE(Contradicts(estimate,
                           covariance,
                           moved((Vector6d() << 0.15, 0, 0, 0, 0, 0).finished()),
                           found_covariance,
                           0.999));
  // Two rooms away (the next door, 4.5 m): a kidnap.
  EXPECT_TRUE(Contradicts(estimate,
                          covariance,
                          moved((Vector6d() << 4.5, 0, 0, 0, 0, 0).finished()),
                          found_covariance,
                          0.999));
  // The same place, turned 20 degrees: 14 sigma of the heading. A kidnap too.
  EXPECT_TRUE(Contradicts(estimate,
                          covariance,
                          moved((Vector6d() << 0, 0, 0, 0, 20 * kDeg, 0).finished()),
                          found_covariance,
                          0.999));
  // The boundary is the chi-squared quantile: just inside and just outside along one axis.
  const double sigma_x = std::sqrt(covariance(0, 0) + found_covariance(0, 0));
  const double limit = std::sqrt(ChiSquaredQuantile(6, 0.999)) * sigma_x;
  EXPECT_FALSE(Contradicts(estimate,
                           covariance,
                           moved((Vector6d() << 0.99 * limit, 0, 0, 0, 0, 0).finished()),
                           found_covariance,
                           0.999));
  EXPECT_TRUE(Contradicts(estimate,
                          covariance,
                          moved((Vector6d() << 1.01 * limit, 0, 0, 0, 0, 0).finished()),
                          found_covariance,
                          0.999));
}

}  // namespace
}  // namespace mbfuse
