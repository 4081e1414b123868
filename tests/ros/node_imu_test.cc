// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_node with ~imu0 (ctest label "ros"):
//  - images: a generated sequence with its IMU, written by mbfuse_to_bag and played by rosbag,
//    gives mbfuse_run's online trajectory with the same IMU, and a twist at every frame;
//  - measurements: the simulated streams with their IMU, as Odometry, PoseWithCovarianceStamped
//    and sensor_msgs/Imu, give mbfuse_sim_bench's smoothing+imu estimates, and the twist is the
//    estimate's velocity in base_link with its covariance.
#include <algorithm>
#include <filesystem>
#include <map>

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>

#include "imu_input.h"
#include "mbfuse/io/imu_file.h"
#include "mbfuse/measurement_streams/measurement_streams.h"
#include "mbfuse/runner/run.h"
#include "ros_conversions.h"
#include "ros_node_fixture.h"
#include "sim_bench_runner.h"

namespace mbfuse::testing {
namespace {

using ros_bridge::FromPoseMsg;
using ros_bridge::ToNanoseconds;
using ros_bridge::ToRosTime;

TEST_F(RosNodeTest, ImagesWithAnImuGiveMbfuseRunsTrajectoryAndATwist) {
  const std::string sequence = (RosEnvironment::work / "hallway_imu").string();
  const std::string bag = (RosEnvironment::work / "hallway_imu.bag").string();
  ChildProcess gen({MBFUSE_GEN,
                    "--scenario",
                    "hallway",
                    "--frames",
                    "150",
                    "--imu",
                    "bmi055",
                    "--out",
                    sequence,
                    "--quiet"},
                   (RosEnvironment::work / "gen_imu.log").string());
  ASSERT_EQ(gen.Wait(600s), 0) << (RosEnvironment::work / "gen_imu.log");
  ChildProcess to_bag({MBFUSE_TO_BAG, sequence, bag, "--quiet"},
                      (RosEnvironment::work / "to_bag_imu.log").string());
  ASSERT_EQ(to_bag.Wait(300s), 0) << (RosEnvironment::work / "to_bag_imu.log");

  const auto node = StartNode({"_model:=" + sequence + "/model/building.cao",
                               "rgb/image_rect_color:=/camera/rgb/image_rect_color",
                               "depth_registered/image_raw:=/camera/depth_registered/image_raw",
                               "rgb/camera_info:=/camera/rgb/camera_info",
                               "_queue_size:=400",
                               "_imu0:=/imu/data",
                               "_imu0_calibration:=" + sequence + "/imu.yaml"},
                              "node_images_imu.log");
  ChildProcess play({"rosbag", "play", "-q", "--wait-for-subscribers", "-r", "0.5", bag},
                    (RosEnvironment::work / "play_imu.log").string());
  ASSERT_EQ(play.Wait(600s), 0) << (RosEnvironment::work / "play_imu.log");
  const Counts counts = WaitUntilDrained(150);
  EXPECT_EQ(Count(counts, "frames_processed"), 150);
  EXPECT_EQ(Count(counts, "frames_dropped"), 0);
  EXPECT_EQ(Count(counts, "frames_without_imu"), 0);
  EXPECT_GT(Count(counts, "imu"), 150 * 6);

  const RunOutput reference = RunSequence(sequence, RunOptions());  // With its IMU (imu.use).
  ASSERT_GT(reference.report["imu"]["steps"].get<int>(), 100);
  const std::vector<nav_msgs::Odometry> received = Received();
  ASSERT_EQ(received.size(), reference.online.size());
  double worst_m = 0.0;
  int with_twist = 0;
  for (size_t i = 0; i < received.size(); ++i) {
    ASSERT_EQ(ToNanoseconds(received[i].header.stamp) - kEpochNs, reference.online[i].t_ns);
    worst_m = std::max(
        worst_m, PoseMinus(FromPoseMsg(received[i].pose.pose), reference.online[i].T_M_C).norm());
    with_twist += received[i].twist.covariance[0] < 1.0 ? 1 : 0;  // Not the unknown 1e6.
  }
  // Identical but for rounding: the stamps are epoch stamps here (~1e18 ns), which the
  // preintegration once rounded to 128 ns in a double (4.6e-5 apart, from the second frame on).
  EXPECT_LE(worst_m, 1e-9);
  EXPECT_GE(with_twist, static_cast<int>(received.size()) - 1);  // All but the first pose.
  std::printf("images with an IMU: %zu poses, largest difference to mbfuse_run %.3g, %d twists\n",
              received.size(),
              worst_m,
              with_twist);
}

TEST_F(RosNodeTest, MeasurementsWithAnImuGiveTheSimBenchsEstimatesAndATwist) {
  StreamOptions options;
  options.duration_s = 10.0;
  options.imu = *ImuModelNamed("bmi055");
  const SimulatedStreams streams = SimulateStreams(StreamScenario::kCorridorWalk, options, 2);
  ASSERT_TRUE(streams.imu);
  FuserOptions fuser_options;
  fuser_options.imu = *streams.imu;
  std::vector<Verdict> verdicts;
  // The twist the node should publish after each odometry step: TwistOfBody of the reference
  // fuser's estimate, its LatestMotion and the last reading (T_B_C the identity).
  std::map<int64_t, ros_bridge::BodyTwist> expected_at;
  {
    const auto fuser = MakeFuser(FusionMode::kSmoothing, fuser_options);
    Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
    int64_t last_ns = 0;
    double interval_s = 0.0;
    for (const StreamEvent& event : streams.events) {
      if (event.kind == StreamEvent::Kind::kImu) {
        fuser->AddImu(event.imu);
        interval_s = last_ns == 0 ? 0.0 : (event.imu.t_ns - last_ns) * 1e-9;
        last_ns = event.imu.t_ns;
        gyro = event.imu.gyro;
        continue;
      }
      if (event.kind == StreamEvent::Kind::kOdometry)
        fuser->AddOdometry(event.odometry);
      else
        verdicts.push_back(fuser->AddAbsolute(event.absolute));
      const PoseEstimate latest = *fuser->Latest();
      const MotionEstimate motion = *fuser->LatestMotion();
      if (event.kind == StreamEvent::Kind::kOdometry && !expected_at.count(latest.t_ns)) {
        expected_at[latest.t_ns] =
            ros_bridge::TwistOfBody(latest, motion, gyro, interval_s, *streams.imu, {});
      }
    }
  }
  const ModeRun reference = RunMode(FusionMode::kSmoothing, SmootherOptions(), streams, true);
  ImuCalibration calibration;
  calibration.noise = streams.imu->noise;
  calibration.T_C_I = streams.imu->T_C_I;
  const std::string calibration_path = (RosEnvironment::work / "imu.yaml").string();
  WriteImuCalibration(calibration_path, calibration);

  const auto node = StartNode({"_input:=measurements",
                               "_odom0:=/wheel/odom",
                               "_pose0:=/visp/pose",
                               "_imu0:=/imu/data",
                               "_imu0_frame:=imu_link",
                               "_imu0_calibration:=" + calibration_path},
                              "node_imu.log");
  ros::NodeHandle nh;
  ros::Publisher odometry_pub = nh.advertise<nav_msgs::Odometry>("/wheel/odom", 1000);
  ros::Publisher pose_pub =
      nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("/visp/pose", 1000);
  ros::Publisher imu_pub = nh.advertise<sensor_msgs::Imu>("/imu/data", 1000);
  ASSERT_TRUE(WaitFor(
      [&] {
        return odometry_pub.getNumSubscribers() > 0 && pose_pub.getNumSubscribers() > 0 &&
               imu_pub.getNumSubscribers() > 0;
      },
      20s));
  PublishStreams(streams.events, verdicts, odometry_pub, pose_pub, &imu_pub);
  const std::vector<nav_msgs::Odometry> online = OnlineEstimates();
  ASSERT_EQ(online.size(), reference.online.size());
  double worst_m = 0.0, worst_twist = 0.0, worst_twist_covariance = 0.0;
  std::vector<double> velocity_errors;
  double velocity_nees = 0.0;
  int nees_count = 0;
  for (size_t i = 0; i < online.size(); ++i) {
    const int64_t t_ns = ToNanoseconds(online[i].header.stamp) - kEpochNs;
    ASSERT_EQ(t_ns, reference.online[i].t_ns);
    const Pose3 pose = FromPoseMsg(online[i].pose.pose);
    worst_m = std::max(worst_m, PoseMinus(pose, reference.online[i].T_M_C).norm());
    const auto& twist = online[i].twist;
    if (i == 0) {  // The first estimate (the initial pose) comes before any odometry.
      continue;
    }
    ASSERT_TRUE(expected_at.count(t_ns)) << t_ns;
    const ros_bridge::BodyTwist& want = expected_at.at(t_ns);
    Vector6d got;
    got << twist.twist.linear.x, twist.twist.linear.y, twist.twist.linear.z, twist.twist.angular.x,
        twist.twist.angular.y, twist.twist.angular.z;
    Vector6d wanted;
    wanted << want.linear, want.angular;
    worst_twist = std::max(worst_twist, (got - wanted).norm());
    const Matrix6d covariance =
        Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(twist.covariance.data());
    worst_twist_covariance = std::max(
        worst_twist_covariance, (covariance - want.covariance).norm() / want.covariance.norm());
    // Against the truth: the camera's velocity (base_link is the camera here), by differences.
    const auto k = static_cast<size_t>(
        std::lower_bound(streams.stamps_ns.begin(), streams.stamps_ns.end(), t_ns) -
        streams.stamps_ns.begin());
    if (k + 1 < streams.stamps_ns.size()) {
      const double dt = (streams.stamps_ns[k + 1] - streams.stamps_ns[k - 1]) * 1e-9;
      const Eigen::Vector3d v_M =
          (streams.groundtruth[k + 1].translation() - streams.groundtruth[k - 1].translation()) /
          dt;
      const Eigen::Vector3d v_B = streams.groundtruth[k].rotation().conjugate() * v_M;
      const Eigen::Vector3d error = got.head<3>() - v_B;
      velocity_errors.push_back(error.norm());
      velocity_nees += error.dot(covariance.topLeftCorner<3, 3>().ldlt().solve(error));
      ++nees_count;
    }
  }
  EXPECT_LT(worst_m, 1e-6);
  EXPECT_LT(worst_twist, 1e-6);
  EXPECT_LT(worst_twist_covariance, 1e-6);
  std::sort(velocity_errors.begin(), velocity_errors.end());
  const double median_velocity_error = velocity_errors.at(velocity_errors.size() / 2);
  EXPECT_LT(median_velocity_error, 0.05);
  velocity_nees /= nees_count;
  EXPECT_LT(velocity_nees, 9.0);  // 3.7 measured: inside its covariance, not confidently wrong.
  EXPECT_EQ(FreshCount("odometry_without_imu"), 0);
  EXPECT_GT(FreshCount("imu"), 1000);
  std::printf(
      "imu: %zu estimates, largest difference %.3g m, twist %.3g (covariance %.3g); "
      "velocity error median %.3f m/s, NEES %.2f (3 if consistent)\n",
      online.size(),
      worst_m,
      worst_twist,
      worst_twist_covariance,
      median_velocity_error,
      velocity_nees);
}

}  // namespace
}  // namespace mbfuse::testing
