// SPDX-License-Identifier: BSD-3-Clause
// Every mode: bad input throws std::invalid_argument with a message and changes nothing.
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

#include "testing/fuser_helpers.h"

namespace mbfuse {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class InputContract : public ::testing::TestWithParam<FusionMode> {
 protected:
  void SetUp() override {
    fuser_ = MakeFuser(GetParam());
    StreamOptions options = testing::ConsistentOptions();
    options.duration_s = 0.5;
    sequence_ = SimulateStreams(StreamScenario::kChain, options, 42);
    testing::RunFuser(*fuser_, sequence_);
    before_ = fuser_->Trajectory();
    diagnostics_before_ = fuser_->diagnostics();
  }

  RelativePose NextOdometry() const {
    RelativePose odometry = sequence_.events[1].odometry;
    odometry.t_from_ns = sequence_.stamps_ns.back();
    odometry.t_to_ns = odometry.t_from_ns + 33'000'000;
    return odometry;
  }
  AbsolutePose LatestAbsolute() const {
    AbsolutePose absolute = sequence_.events[0].absolute;
    absolute.t_ns = sequence_.stamps_ns.back();
    absolute.T_M_C = sequence_.groundtruth.back();
    return absolute;
  }

  void ExpectUnchanged() const {
    const auto after = fuser_->Trajectory();
    ASSERT_EQ(after.size(), before_.size());
    EXPECT_EQ(after.back().T_M_C.ToVector(), before_.back().T_M_C.ToVector());
    EXPECT_EQ(fuser_->diagnostics().odometry_received, diagnostics_before_.odometry_received);
    EXPECT_EQ(fuser_->diagnostics().absolute_received, diagnostics_before_.absolute_received);
  }

  template <typename Call>
  void ExpectRejected(Call call, const char* expected_words) {
    try {
      call();
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(expected_words), std::string::npos) << e.what();
    }
    ExpectUnchanged();
  }

  std::unique_ptr<Fuser> fuser_;
  SimulatedStreams sequence_;
  std::vector<PoseEstimate> before_;
  Diagnostics diagnostics_before_;
};

TEST_P(InputContract, RejectsNaNPoses) {
  RelativePose odometry = NextOdometry();
  odometry.T_from_to = Pose3(Eigen::Vector3d(kNaN, 0, 0), Eigen::Quaterniond::Identity());
  ExpectRejected([&] { fuser_->AddOdometry(odometry); }, "NaN");
  AbsolutePose absolute = LatestAbsolute();
  absolute.T_M_C = Pose3(Eigen::Vector3d::Zero(), Eigen::Quaterniond(kNaN, 0, 0, 0));
  ExpectRejected([&] { fuser_->AddAbsolute(absolute); }, "NaN");
}

TEST_P(InputContract, RejectsCovariancesThatAreNotSymmetricPositiveDefinite) {
  RelativePose odometry = NextOdometry();
  odometry.covariance(0, 0) = -1.0;
  ExpectRejected([&] { fuser_->AddOdometry(odometry); }, "positive definite");
  AbsolutePose absolute = LatestAbsolute();
  absolute.covariance(0, 1) = 0.5;
  ExpectRejected([&] { fuser_->AddAbsolute(absolute); }, "symmetric");
  absolute.covariance = Matrix6d::Identity();
  absolute.covariance(4, 4) = kNaN;
  ExpectRejected([&] { fuser_->AddAbsolute(absolute); }, "NaN");
}

TEST_P(InputContract, RejectsNonUnitQuaternions) {
  AbsolutePose absolute = LatestAbsolute();
  absolute.T_M_C = Pose3(Eigen::Vector3d::Zero(), Eigen::Quaterniond(2, 0, 0, 0));
  ExpectRejected([&] { fuser_->AddAbsolute(absolute); }, "quaternion");
}

TEST_P(InputContract, RejectsTimeGoingBackwards) {
  RelativePose odometry = NextOdometry();
  std::swap(odometry.t_from_ns, odometry.t_to_ns);
  ExpectRejected([&] { fuser_->AddOdometry(odometry); }, "after");
  // A duplicate of the last odometry.
  ExpectRejected([&] { fuser_->AddOdometry(sequence_.events.back().odometry); }, "chain");
}

TEST_P(InputContract, RejectsOdometryThatDoesNotChain) {
  RelativePose odometry = NextOdometry();
  odometry.t_from_ns += 1'000'000;  // A gap of 1 ms.
  odometry.t_to_ns += 1'000'000;
  ExpectRejected([&] { fuser_->AddOdometry(odometry); }, "chain");
}

TEST_P(InputContract, AcceptsValidInputAfterRejections) {
  RelativePose bad = NextOdometry();
  bad.covariance(0, 0) = -1.0;
  EXPECT_THROW(fuser_->AddOdometry(bad), std::invalid_argument);
  fuser_->AddOdometry(NextOdometry());
  // Model mode has no motion model: its estimate stays at the last absolute pose.
  EXPECT_EQ(fuser_->Latest()->t_ns,
            GetParam() == FusionMode::kModel ? before_.back().t_ns : NextOdometry().t_to_ns);
}

INSTANTIATE_TEST_SUITE_P(AllModes,
                         InputContract,
                         ::testing::ValuesIn(AllFusionModes()),
                         [](const auto& param_info) {
                           return std::string(ToString(param_info.param));
                         });

TEST(FuserOptions, InvalidOptionsAreRejectedAtConstruction) {
  FuserOptions bad_gate;
  bad_gate.gate_quantile = 1.5;
  EXPECT_THROW(MakeFuser(FusionMode::kEkf, bad_gate), std::invalid_argument);
  SmootherOptions bad_window;
  bad_window.window_size = 1;
  EXPECT_THROW(MakeFuser(FusionMode::kSmoothing, FuserOptions(), bad_window),
               std::invalid_argument);
  SmootherOptions bad_solver;
  bad_solver.solver.max_num_iterations = -1;
  EXPECT_THROW(MakeFuser(FusionMode::kSmoothing, FuserOptions(), bad_solver),
               std::invalid_argument);
  EXPECT_FALSE(ParseFusionMode("kalman").has_value());
  EXPECT_EQ(ParseFusionMode("smoothing"), FusionMode::kSmoothing);
}

// Odometry that arrives before the first absolute pose is kept and replayed forward.
TEST(Fuser, ReplaysOdometryThatArrivedBeforeInitialization) {
  StreamOptions options = testing::ConsistentOptions();
  options.duration_s = 1.0;
  const SimulatedStreams sequence = SimulateStreams(StreamScenario::kChain, options, 3);
  auto fuser = MakeFuser(FusionMode::kSmoothing);
  int odometry = 0;
  for (const StreamEvent& event : sequence.events) {
    if (event.kind == StreamEvent::Kind::kOdometry && odometry++ < 10) {
      fuser->AddOdometry(event.odometry);
    }
  }
  EXPECT_FALSE(fuser->Latest().has_value());
  // The tracker's first pose is for frame 4: frames 5..10 are replayed from it.
  AbsolutePose first;
  first.t_ns = sequence.stamps_ns[4];
  first.T_M_C = sequence.groundtruth[4];
  first.covariance = 1e-6 * Matrix6d::Identity();
  EXPECT_EQ(fuser->AddAbsolute(first), Verdict::kInitialized);
  EXPECT_EQ(fuser->Latest()->t_ns, sequence.stamps_ns[10]);
  EXPECT_EQ(fuser->diagnostics().odometry_dropped, 4);
  EXPECT_LT((fuser->Latest()->T_M_C.translation() - sequence.groundtruth[10].translation()).norm(),
            0.02);
}

}  // namespace
}  // namespace mbfuse
