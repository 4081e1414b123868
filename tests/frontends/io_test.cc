// SPDX-License-Identifier: BSD-3-Clause
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mbfuse/common/tum_trajectory.h"
#include "mbfuse/io/depth_registration.h"
#include "mbfuse/io/tum_sequence.h"
#include "mbfuse/io/visp_castle_sequence.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

using testing::TempDir;
using testing::WriteText;

TEST(TumFilesTest, SecondsParseExactlyToNanoseconds) {
  int64_t t = 0;
  ASSERT_TRUE(ParseSecondsToNs("1305031102.175304", &t));
  EXPECT_EQ(t, 1305031102175304000);
  ASSERT_TRUE(ParseSecondsToNs("0.0333330", &t));
  EXPECT_EQ(t, 33333000);
  ASSERT_TRUE(ParseSecondsToNs("12", &t));
  EXPECT_EQ(t, 12000000000);
  ASSERT_TRUE(ParseSecondsToNs("1.0000000006", &t));  // Ten decimals: rounded.
  EXPECT_EQ(t, 1000000001);
  EXPECT_FALSE(ParseSecondsToNs("-1.0", &t));
  EXPECT_FALSE(ParseSecondsToNs("1.2.3", &t));
  EXPECT_FALSE(ParseSecondsToNs("abc", &t));
  EXPECT_FALSE(ParseSecondsToNs("", &t));
  // Stamps beyond int64 nanoseconds (9223372036.854775807 s) are refused, not wrapped: a signed
  // overflow found by fuzzing the parser (40000000000.0 wrapped to a negative stamp).
  EXPECT_FALSE(ParseSecondsToNs("40000000000.0", &t));
  EXPECT_FALSE(ParseSecondsToNs("9223372037", &t));
  EXPECT_FALSE(ParseSecondsToNs("9223372036.854775808", &t));
  EXPECT_FALSE(ParseSecondsToNs("9223372036.8547758075", &t));  // Rounds up past the limit.
  ASSERT_TRUE(ParseSecondsToNs("9223372036.854775807", &t));
  EXPECT_EQ(t, std::numeric_limits<int64_t>::max());
  ASSERT_TRUE(ParseSecondsToNs("0.9999999996", &t));  // Rounding carries into the seconds.
  EXPECT_EQ(t, 1000000000);
  EXPECT_EQ(FormatSeconds(1305031102175304000, 6), "1305031102.175304");
  EXPECT_EQ(FormatSeconds(33333000, 6), "0.033333");
}

TEST(TumFilesTest, TrajectoryRoundTripAndErrors) {
  TempDir dir;
  std::vector<StampedPose> poses(3);
  for (int i = 0; i < 3; ++i) {
    poses[i].t_ns = 1305031102175304000 + i * 33333000;
    poses[i].T_M_C =
        Pose3(Eigen::Vector3d(0.1 * i, -2.0, 3.25),
              Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d::UnitY())));
  }
  WriteTumTrajectory(dir / "t.txt", poses);
  const std::vector<StampedPose> read = ReadTumTrajectory(dir / "t.txt");
  ASSERT_EQ(read.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(read[i].t_ns, poses[i].t_ns);
    EXPECT_LT((read[i].T_M_C.translation() - poses[i].T_M_C.translation()).norm(), 1e-9);
    EXPECT_LT(read[i].T_M_C.rotation().angularDistance(poses[i].T_M_C.rotation()), 1e-8);
  }
  WriteText(dir / "short.txt", "# header\n1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 1\n");
  MBFUSE_EXPECT_THROW_WITH(ReadTumTrajectory(dir / "short.txt"), std::runtime_error, "short.txt:3");
  WriteText(dir / "order.txt", "2.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n");
  MBFUSE_EXPECT_THROW_WITH(
      ReadTumTrajectory(dir / "order.txt"), std::runtime_error, "order.txt:2", "not after");
  WriteText(dir / "dup.txt", "1.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n");
  MBFUSE_EXPECT_THROW_WITH(ReadTumTrajectory(dir / "dup.txt"), std::runtime_error, "dup.txt:2");
  WriteText(dir / "nan.txt", "1.0 nan 0 0 0 0 0 1\n");
  MBFUSE_EXPECT_THROW_WITH(ReadTumTrajectory(dir / "nan.txt"), std::runtime_error, "nan.txt:1");
  WriteText(dir / "zeroq.txt", "1.0 0 0 0 0 0 0 0\n");
  MBFUSE_EXPECT_THROW_WITH(ReadTumTrajectory(dir / "zeroq.txt"), std::runtime_error, "quaternion");
  MBFUSE_EXPECT_THROW_WITH(ReadTumTrajectory(dir / "none.txt"), std::runtime_error, "none.txt");
}

TEST(TumFilesTest, AssociationIsGreedyClosestFirstAndOneToOne) {
  const int64_t ms = 1'000'000;
  const auto pairs = AssociateStamps(
      {0, 33 * ms, 66 * ms, 100 * ms}, {1 * ms, 34 * ms, 70 * ms, 140 * ms}, 20 * ms);
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[2], std::make_pair(size_t{2}, size_t{2}));
  // b = 6 is 6 from a = 0 and 4 from a = 10: the closer one takes it.
  const auto greedy = AssociateStamps({0, 10 * ms}, {6 * ms}, 20 * ms);
  ASSERT_EQ(greedy.size(), 1u);
  EXPECT_EQ(greedy[0], std::make_pair(size_t{1}, size_t{0}));
}

// A folder laid out exactly like a real TUM download: comment headers, unequal rgb and depth
// stamps, ground truth at its own rate, no camera.yaml.
std::string MakeTumLikeFolder(const TempDir& dir) {
  std::string folder = dir / "rgbd_dataset_freiburg1_xyz";
  std::filesystem::create_directories(folder + "/rgb");
  std::filesystem::create_directories(folder + "/depth");
  std::string rgb =
      "# color images\n# file: 'rgbd_dataset_freiburg1_xyz.bag'\n# timestamp filename\n";
  std::string depth =
      "# depth maps\n# file: 'rgbd_dataset_freiburg1_xyz.bag'\n# timestamp filename\n";
  const char* rgb_stamps[] = {"1305031102.175304", "1305031102.211214", "1305031102.243211"};
  const char* depth_stamps[] = {
      "1305031102.160407", "1305031102.194330", "1305031102.226738", "1305031102.262886"};
  for (int i = 0; i < 4; ++i) {
    if (i < 3) {
      cv::imwrite(folder + "/rgb/" + rgb_stamps[i] + ".png",
                  cv::Mat(480, 640, CV_8UC3, cv::Scalar(10 * i, 20, 30)));
      rgb += std::string(rgb_stamps[i]) + " rgb/" + rgb_stamps[i] + ".png\n";
    }
    cv::imwrite(folder + "/depth/" + depth_stamps[i] + ".png",
                cv::Mat(480, 640, CV_16UC1, cv::Scalar(5000 + i)));
    depth += std::string(depth_stamps[i]) + " depth/" + depth_stamps[i] + ".png\n";
  }
  WriteText(folder + "/rgb.txt", rgb);
  WriteText(folder + "/depth.txt", depth);
  WriteText(folder + "/groundtruth.txt",
            "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n"
            "1305031098.6659 1.3563 0.6305 1.6380 0.6132 0.5962 -0.3311 -0.3986\n"
            "1305031098.6758 1.3543 0.6306 1.6360 0.6129 0.5966 -0.3316 -0.3980\n");
  return folder;
}

TEST(TumSequenceTest, ReadsARealTumLayoutUnchanged) {
  TempDir dir;
  TumSequence sequence(MakeTumLikeFolder(dir));
  EXPECT_EQ(sequence.size(), 3);
  EXPECT_NEAR(sequence.camera().fx, 517.306408, 1e-9);  // freiburg1 from the folder name.
  EXPECT_NE(sequence.description().find("freiburg1"), std::string::npos);
  EXPECT_EQ(sequence.groundtruth().size(), 2u);
  const FrameResult first = sequence.Next();
  ASSERT_EQ(first.status, FrameStatus::kFrame) << first.message;
  EXPECT_EQ(first.frame.t_ns, 1305031102175304000);
  EXPECT_EQ(first.frame.depth_m.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(first.frame.depth_m.at<float>(0, 0), 1.0f);
  // rgb .211214 is 16.9 ms from depth .194330 and 15.5 ms from .226738: associate.py takes the
  // closer, and .243211 then pairs with .262886 (19.7 ms); depth .194330 stays unused.
  EXPECT_FLOAT_EQ(sequence.Next().frame.depth_m.at<float>(0, 0), 5002.0f / 5000.0f);
  EXPECT_FLOAT_EQ(sequence.Next().frame.depth_m.at<float>(0, 0), 5003.0f / 5000.0f);
  EXPECT_EQ(sequence.Next().status, FrameStatus::kEnd);
}

TEST(TumSequenceTest, BadFoldersAndFilesGiveClearErrors) {
  TempDir dir;
  MBFUSE_EXPECT_THROW_WITH(
      TumSequence(dir / "nothing"), std::runtime_error, "nothing", "not a sequence folder");
  const std::string folder = MakeTumLikeFolder(dir);
  std::filesystem::remove(folder + "/depth.txt");
  MBFUSE_EXPECT_THROW_WITH(TumSequence{folder}, std::runtime_error, "depth.txt");
  WriteText(folder + "/depth.txt", "# depth\n1305031102.160407 depth/x.png\ngarbage\n");
  MBFUSE_EXPECT_THROW_WITH(
      TumSequence{folder}, std::runtime_error, "depth.txt:3", "timestamp filename");
  WriteText(folder + "/depth.txt", "99.0 depth/x.png\n");
  MBFUSE_EXPECT_THROW_WITH(TumSequence{folder}, std::runtime_error, "no colour image has a depth");
  WriteText(folder + "/rgb.txt", "2.0 rgb/a.png\n1.0 rgb/b.png\n");
  MBFUSE_EXPECT_THROW_WITH(TumSequence{folder}, std::runtime_error, "rgb.txt:2", "not after");
}

TEST(TumSequenceTest, AMissingOrBadFrameIsSkippedAndReadingGoesOn) {
  TempDir dir;
  const std::string folder = MakeTumLikeFolder(dir);
  std::filesystem::remove(folder + "/rgb/1305031102.175304.png");
  cv::imwrite(folder + "/depth/1305031102.226738.png", cv::Mat(240, 320, CV_16UC1, cv::Scalar(1)));
  TumSequence sequence(folder);
  const FrameResult missing = sequence.Next();
  EXPECT_EQ(missing.status, FrameStatus::kSkipped);
  EXPECT_NE(missing.message.find("1305031102.175304.png"), std::string::npos) << missing.message;
  const FrameResult wrong_size = sequence.Next();
  EXPECT_EQ(wrong_size.status, FrameStatus::kSkipped);
  EXPECT_NE(wrong_size.message.find("320x240"), std::string::npos) << wrong_size.message;
  EXPECT_EQ(sequence.Next().status, FrameStatus::kFrame);
  EXPECT_EQ(sequence.Next().status, FrameStatus::kEnd);
}

TEST(TumSequenceTest, CorruptPngIsSkipped) {
  TempDir dir;
  const std::string folder = MakeTumLikeFolder(dir);
  WriteText(folder + "/rgb/1305031102.175304.png", "\x89PNG\r\n\x1a\n truncated");
  TumSequence sequence(folder);
  const FrameResult corrupt = sequence.Next();
  EXPECT_EQ(corrupt.status, FrameStatus::kSkipped);
  EXPECT_NE(corrupt.message.find("unreadable"), std::string::npos);
}

// ViSP's own synthetic RGB-D sequence (visp-images-data), data nobody here made.
std::string CastleFolder() { return VispImagesRoot() + "/mbt-depth/Castle-simu"; }

TEST(VispCastleSequenceTest, ReadsFramesGroundTruthAndIntrinsics) {
  ASSERT_TRUE(std::filesystem::exists(CastleFolder()))
      << "visp-images-data is not installed (scripts/install_dependencies.sh installs it)";
  VispCastleSequence sequence(CastleFolder());
  EXPECT_EQ(sequence.size(), 40);
  EXPECT_EQ(sequence.camera().fx, 700.0);
  EXPECT_EQ(sequence.camera().cx, 320.0);
  const std::vector<StampedPose> truth = sequence.groundtruth();
  ASSERT_EQ(truth.size(), 40u);
  // Camera_001.txt is cMo; the ground truth is its inverse.
  const Pose3 cMo = ReadHomogeneousMatrix(CastleFolder() + "/CameraPose/Camera_001.txt");
  EXPECT_LT((truth[0].T_M_C * cMo).translation().norm(), 1e-12);
  EXPECT_NEAR(cMo.translation().z(), 0.60107, 1e-4);
  const FrameResult frame = sequence.Next();
  ASSERT_EQ(frame.status, FrameStatus::kFrame) << frame.message;
  double min_depth = 0.0, max_depth = 0.0;
  cv::minMaxLoc(frame.frame.depth_m, nullptr, &max_depth);
  cv::Mat valid = frame.frame.depth_m > 0;
  cv::minMaxLoc(frame.frame.depth_m, &min_depth, nullptr, nullptr, nullptr, valid);
  EXPECT_GT(min_depth, 0.3);  // The castle is 0.4-0.8 m from the camera.
  EXPECT_LT(max_depth, 1.0);
}

// Intersection over union of the depth silhouette, shifted by `shift` px, and the image's.
double SilhouetteIou(const cv::Mat& depth, const cv::Mat& bgr, int shift) {
  cv::Mat gray, object;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  cv::absdiff(gray, cv::Scalar(gray.at<uint8_t>(0, 0)), object);  // The background is uniform.
  object = object > 10;
  cv::Mat shifted;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, shift, 0, 1, 0);
  cv::warpAffine(depth > 0, shifted, M, depth.size(), cv::INTER_NEAREST);
  return cv::countNonZero(shifted & object) /
         static_cast<double>(cv::countNonZero(shifted | object));
}

TEST(VispCastleSequenceTest, RawDepthIsOffsetFiveCentimetresAndRegistrationAlignsIt) {
  // Measured fact about ViSP's data: the raw depth silhouette sits 64 px off the colour image's
  // (a 5 cm baseline at ~0.55 m with f = 700), so the reader registers it.
  const cv::Mat raw = ReadVispDepthBin(CastleFolder() + "/Depth/Depth_0001.bin",
                                       VispCastleSequence::kMetresPerUnit);
  VispCastleSequence sequence(CastleFolder());
  const FrameResult frame = sequence.Next();
  ASSERT_EQ(frame.status, FrameStatus::kFrame);
  int best_raw = 0;
  for (int s = -100; s <= 100; s += 2) {
    if (SilhouetteIou(raw, frame.frame.bgr, s) > SilhouetteIou(raw, frame.frame.bgr, best_raw))
      best_raw = s;
  }
  EXPECT_NEAR(best_raw, 64, 4);
  EXPECT_LT(SilhouetteIou(raw, frame.frame.bgr, 0), 0.5);
  EXPECT_GT(SilhouetteIou(frame.frame.depth_m, frame.frame.bgr, 0), 0.93);
  for (int s : {-3, 3}) {
    EXPECT_LT(SilhouetteIou(frame.frame.depth_m, frame.frame.bgr, s),
              SilhouetteIou(frame.frame.depth_m, frame.frame.bgr, 0));
  }
}

TEST(VispCastleSequenceTest, BadFilesNameThemselves) {
  TempDir dir;
  WriteText(dir / "short.bin", std::string("\x10\x00\x00\x00\x10\x00\x00\x00\x01\x02", 10));
  MBFUSE_EXPECT_THROW_WITH(
      ReadVispDepthBin(dir / "short.bin", 1e-3), std::runtime_error, "short.bin", "truncated");
  // A header that declares 10000 x 10000 (the largest accepted) over 10 bytes of data is refused
  // by its size, before 200 MB are allocated for it.
  WriteText(dir / "huge.bin", std::string("\x10\x27\x00\x00\x10\x27\x00\x00\x01\x02", 10));
  MBFUSE_EXPECT_THROW_WITH(ReadVispDepthBin(dir / "huge.bin", 1e-3),
                           std::runtime_error,
                           "huge.bin",
                           "10000x10000, 200000008 bytes; the file has 10");
  WriteText(dir / "header.bin", "");
  MBFUSE_EXPECT_THROW_WITH(
      ReadVispDepthBin(dir / "header.bin", 1e-3), std::runtime_error, "bad header");
  WriteText(dir / "pose.txt", "1 0 0 0\n0 1 0 0\n0 0 2 0\n0 0 0 1\n");
  MBFUSE_EXPECT_THROW_WITH(
      ReadHomogeneousMatrix(dir / "pose.txt"), std::runtime_error, "pose.txt", "rigid");
  MBFUSE_EXPECT_THROW_WITH(VispCastleSequence(dir.str()), std::runtime_error, "Castle-simu");
}

// librealsense's deprojection ("inverse Brown-Conrady"): the pixel's normalised coordinates
// straight through the polynomial, as its rs2_deproject_pixel_to_point writes it out.
TEST(DepthRegistrationTest, InverseBrownConradyBendsTheRayAsLibrealsenseDoes) {
  PinholeCamera camera = KinectCamera();
  InverseBrownConrady lift;
  EXPECT_TRUE(lift.IsPinhole());
  EXPECT_LT((lift.Ray(camera, 100, 50) - camera.Ray(100, 50)).norm(), 1e-15);
  lift.k = {0.165, -0.05, 0.004, 0.005, 0.25};
  EXPECT_FALSE(lift.IsPinhole());
  const double x = (100 - camera.cx) / camera.fx, y = (50 - camera.cy) / camera.fy;
  const double r2 = x * x + y * y;
  const double f = 1 + 0.165 * r2 - 0.05 * r2 * r2 + 0.25 * r2 * r2 * r2;
  const Eigen::Vector3d expected(x * f + 2 * 0.004 * x * y + 0.005 * (r2 + 2 * x * x),
                                 y * f + 2 * 0.005 * x * y + 0.004 * (r2 + 2 * y * y),
                                 1.0);
  EXPECT_LT((lift.Ray(camera, 100, 50) - expected).norm(), 1e-15);
  EXPECT_NEAR(lift.Ray(camera, camera.cx, camera.cy).head<2>().norm(), 0.0, 1e-15);
}

TEST(DepthRegistrationTest, IdentityKeepsDepthAndATranslationShiftsIt) {
  PinholeCamera camera = KinectCamera();
  cv::Mat depth(camera.height, camera.width, CV_32FC1, cv::Scalar(2.0f));
  const cv::Mat same = RegisterDepth(depth, camera, Pose3::Identity(), camera);
  EXPECT_EQ(cv::norm(same, depth, cv::NORM_INF), 0.0);
  // Colour camera 10 cm to the depth camera's left: a plane at 2 m moves 525 * 0.1 / 2 px right.
  cv::Mat block = cv::Mat::zeros(camera.height, camera.width, CV_32FC1);
  block(cv::Rect(300, 200, 10, 10)) = 2.0f;
  const cv::Mat moved = RegisterDepth(
      block, camera, Pose3(Eigen::Vector3d(0.1, 0, 0), Eigen::Quaterniond::Identity()), camera);
  const cv::Moments m = cv::moments(moved > 0, true);
  EXPECT_NEAR(m.m10 / m.m00, 304.5 + 26.25, 0.6);
}

}  // namespace
}  // namespace mbfuse
