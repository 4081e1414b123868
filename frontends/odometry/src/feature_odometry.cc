// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <deque>
#include <optional>
#include <stdexcept>
#include <utility>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "mbfuse/common/stopwatch.h"
#include "mbfuse/odometry/rgbd_odometry.h"
#include "motion_estimation.h"

namespace mbfuse {
namespace {

using internal::FeatureMatch;

struct FrameFeatures {
  int64_t t_ns = 0;
  std::vector<cv::KeyPoint> keypoints;  // Only those with valid depth.
  cv::Mat descriptors;
  std::vector<Eigen::Vector3d> points;  // Camera frame.
  Pose3 T_odom_C;                       // Chained odometry, to pick closure candidates.
  cv::Mat coarse_depth;  // Depth at every kCoarse-th pixel (the nearest); for the depth check only.
};

/// A frame that closes loops and the keyframes it tries, picked when it is processed (their
/// features are shared, not copied); the matching waits until the closures are asked for.
struct ClosingFrame {
  FrameFeatures current;
  std::vector<FrameFeatures> candidates;
};

constexpr int kCoarse = 4;

/// The share of the current frame's depth that the estimated motion carries onto the reference
/// frame's depth, within 3 sigma of the sensor's noise plus 1 cm: near 1 for the camera's own
/// motion in a world that stands still. Features on one object that moves (a person walking by,
/// where nothing else has texture) give the object's motion, and the walls' depth disagrees.
/// Negative when too few pixels could be compared.
double StaticDepthAgreement(const FrameFeatures& ref,
                            const FrameFeatures& cur,
                            const Pose3& T_ref_cur,
                            const PinholeCamera& camera,
                            const OdometryOptions& o) {
  const Eigen::Matrix3d R = T_ref_cur.rotation().toRotationMatrix();
  const Eigen::Vector3d& t = T_ref_cur.translation();
  int compared = 0;
  int agreed = 0;
  for (int y = 0; y < cur.coarse_depth.rows; y += 2) {
    for (int x = 0; x < cur.coarse_depth.cols; x += 2) {
      const double z = cur.coarse_depth.at<float>(y, x);
      if (!(z >= o.min_depth_m && z <= o.max_depth_m))
        continue;
      const Eigen::Vector3d p_ref = R * (z * camera.Ray(kCoarse * x, kCoarse * y)) + t;
      if (p_ref.z() <= o.min_depth_m)
        continue;
      const Eigen::Vector2d uv = camera.Project(p_ref) / kCoarse;
      const int u = static_cast<int>(std::lround(uv.x()));
      const int v = static_cast<int>(std::lround(uv.y()));
      if (u < 0 || v < 0 || u >= ref.coarse_depth.cols || v >= ref.coarse_depth.rows)
        continue;
      const double z_ref = ref.coarse_depth.at<float>(v, u);
      if (!(z_ref >= o.min_depth_m && z_ref <= o.max_depth_m))
        continue;
      const double sigma = o.depth_sigma_coefficient * z_ref * z_ref + o.depth_sigma_floor_m;
      ++compared;
      agreed += std::abs(z_ref - p_ref.z()) < 3.0 * sigma + 0.01 ? 1 : 0;
    }
  }
  constexpr int kMinCompared = 200;
  return compared >= kMinCompared ? static_cast<double>(agreed) / compared : -1.0;
}

class FeatureOdometry final : public RgbdOdometry {
 public:
  FeatureOdometry(const PinholeCamera& camera, const OdometryOptions& options)
      : camera_(camera), options_(options) {
    ValidateCamera(camera, "FeatureOdometry");
    if (options.features == "orb") {
      detector_ = cv::ORB::create(options.max_features);
      norm_ = cv::NORM_HAMMING;
    } else if (options.features == "sift") {
      detector_ = cv::SIFT::create(options.max_features);
      norm_ = cv::NORM_L2;
    } else {
      throw std::invalid_argument("odometry features must be 'orb' or 'sift', not '" +
                                  options.features + "'");
    }
    if (options.min_inliers < 3 || options.ransac_iterations < 1 ||
        !(options.ratio > 0.0 && options.ratio <= 1.0)) {
      throw std::invalid_argument(
          "odometry options: min_inliers >= 3, ransac_iterations >= 1, ratio in (0, 1]");
    }
  }

  OdometryResult Process(const RgbdFrame& frame) override {
    const Stopwatch timer;
    Prepare();
    OdometryResult result;
    auto finish = [&]() {
      result.loop_closures = std::exchange(closures_, {});  // Those nobody took.
      result.time_ms = timer.ElapsedMs();
      return result;
    };
    if (frame.bgr.type() != CV_8UC3 || frame.depth_m.type() != CV_32FC1 ||
        frame.bgr.size() != frame.depth_m.size() || frame.bgr.cols != camera_.width ||
        frame.bgr.rows != camera_.height) {
      result.failure = "frame size or type differs from the odometry's camera";
      return finish();
    }
    if (reference_ && frame.t_ns <= reference_->t_ns) {
      result.failure =
          "timestamp " + std::to_string(frame.t_ns) + " ns is not after the previous frame's";
      return finish();
    }
    FrameFeatures current = Extract(frame);
    if (!first_t_ns_)
      first_t_ns_ = frame.t_ns;
    if (!reference_) {
      reference_ = current;
      AddKeyframe(current);
      result.failure = "first frame";
      return finish();
    }
    internal::MotionEstimate motion = Match(*reference_, current, &result.matches);
    CheckStaticDepth(*reference_, current, &motion);
    if (!motion.ok) {
      result.failure = motion.failure;
      if (++failures_in_a_row_ >= options_.max_failures_in_a_row) {
        // The reference is too old to match any more: restart the chain here.
        current.T_odom_C = reference_->T_odom_C;
        reference_ = current;
        keyframes_.clear();
        AddKeyframe(current);
        failures_in_a_row_ = 0;
        result.restarted = true;
      }
      return finish();
    }
    failures_in_a_row_ = 0;
    result.inliers = motion.inliers;
    RelativePose odometry;
    odometry.t_from_ns = reference_->t_ns;
    odometry.t_to_ns = current.t_ns;
    odometry.T_from_to = motion.T_ref_cur;
    odometry.covariance = motion.covariance;
    result.odometry = odometry;
    current.T_odom_C = reference_->T_odom_C * motion.T_ref_cur;
    if (++successes_ % options_.loop_every_n_frames == 0)
      closing_ = ClosureCandidates(current);
    reference_ = current;
    MaybeAddKeyframe(current);
    return finish();
  }

  std::vector<RelativePose> TakeLoopClosures() override {
    Prepare();
    return std::exchange(closures_, {});
  }

 private:
  /// Matches the last closing frame's loop closures, for whoever takes them first.
  void Prepare() {
    if (!closing_)
      return;
    const ClosingFrame closing = std::move(*closing_);
    closing_.reset();  // Before the matching: what throws there is not tried again.
    for (const FrameFeatures& keyframe : closing.candidates) {
      int matches = 0;
      internal::MotionEstimate motion;
      try {
        motion = Match(keyframe, closing.current, &matches);
      } catch (const std::exception&) {
        continue;  // No closure: on whichever thread this runs, the frames go on the same.
      }
      if (motion.ok)
        closures_.push_back(
            {keyframe.t_ns, closing.current.t_ns, motion.T_ref_cur, motion.covariance});
    }
  }

  FrameFeatures Extract(const RgbdFrame& frame) {
    cv::Mat gray;
    cv::cvtColor(frame.bgr, gray, cv::COLOR_BGR2GRAY);
    if (options_.normalise_brightness) {
      const double mean = cv::mean(gray)[0];
      if (mean > 1.0)
        gray.convertTo(gray, -1, 128.0 / mean);
    }
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat descriptors;
    detector_->detectAndCompute(gray, cv::noArray(), keypoints, descriptors);
    FrameFeatures features;
    features.t_ns = frame.t_ns;
    if (options_.min_static_depth_agreement > 0.0)
      cv::resize(frame.depth_m,
                 features.coarse_depth,
                 cv::Size(frame.depth_m.cols / kCoarse, frame.depth_m.rows / kCoarse),
                 0,
                 0,
                 cv::INTER_NEAREST);
    for (size_t i = 0; i < keypoints.size(); ++i) {
      const int u = static_cast<int>(std::lround(keypoints[i].pt.x));
      const int v = static_cast<int>(std::lround(keypoints[i].pt.y));
      if (u < 0 || v < 0 || u >= frame.depth_m.cols || v >= frame.depth_m.rows)
        continue;
      const double z = frame.depth_m.at<float>(v, u);
      if (!(z >= options_.min_depth_m && z <= options_.max_depth_m))
        continue;  // Also NaN.
      features.keypoints.push_back(keypoints[i]);
      features.descriptors.push_back(descriptors.row(static_cast<int>(i)));
      features.points.push_back(z * camera_.Ray(keypoints[i].pt.x, keypoints[i].pt.y));
    }
    return features;
  }

  internal::MotionEstimate Match(const FrameFeatures& ref,
                                 const FrameFeatures& cur,
                                 int* match_count) {
    std::vector<FeatureMatch> matches;
    if (ref.descriptors.rows >= 2 && cur.descriptors.rows >= 2) {
      std::vector<std::vector<cv::DMatch>> knn;
      cv::BFMatcher(norm_).knnMatch(cur.descriptors, ref.descriptors, knn, 2);
      std::vector<bool> used(ref.keypoints.size(), false);
      for (const auto& pair : knn) {
        if (pair.size() < 2 || pair[0].distance >= options_.ratio * pair[1].distance)
          continue;
        const int r = pair[0].trainIdx;
        if (used[static_cast<size_t>(r)])
          continue;  // One-to-one.
        used[static_cast<size_t>(r)] = true;
        FeatureMatch m;
        m.uv_ref = Eigen::Vector2d(ref.keypoints[r].pt.x, ref.keypoints[r].pt.y);
        m.p_ref = ref.points[static_cast<size_t>(r)];
        m.z_ref = m.p_ref.z();
        m.p_cur = cur.points[static_cast<size_t>(pair[0].queryIdx)];
        matches.push_back(m);
      }
    }
    *match_count = static_cast<int>(matches.size());
    // Seeded by the time since the first frame, not by the epoch: the same recording with
    // shifted stamps (a rosbag's) draws the same samples and gives the same motion.
    return internal::EstimateMotion(
        matches, camera_, options_, options_.seed ^ static_cast<uint64_t>(cur.t_ns - *first_t_ns_));
  }

  /// Refuses a motion that the depth of what stands still does not follow (the chained odometry
  /// only: a closure to an older keyframe sees people in other places, and its own gate follows).
  void CheckStaticDepth(const FrameFeatures& ref,
                        const FrameFeatures& cur,
                        internal::MotionEstimate* motion) const {
    if (!motion->ok || !(options_.min_static_depth_agreement > 0.0))
      return;
    const double agreement = StaticDepthAgreement(ref, cur, motion->T_ref_cur, camera_, options_);
    if (agreement >= 0.0 && agreement < options_.min_static_depth_agreement) {
      motion->ok = false;
      motion->failure = "the depth does not move as the features do (" +
                        std::to_string(static_cast<int>(std::lround(100.0 * agreement))) +
                        " % agrees): they are on something that moves";
    }
  }

  ClosingFrame ClosureCandidates(const FrameFeatures& current) const {
    ClosingFrame closing{current, {}};
    // Newest keyframes first; skip the reference frame itself (odometry already links it).
    for (auto it = keyframes_.rbegin();
         it != keyframes_.rend() &&
         static_cast<int>(closing.candidates.size()) < options_.max_loop_candidates;
         ++it) {
      if (it->t_ns == reference_->t_ns)
        continue;
      const Pose3 T_kf_cur = it->T_odom_C.Inverse() * current.T_odom_C;
      if (T_kf_cur.translation().norm() > options_.loop_candidate_distance_m ||
          T_kf_cur.rotation().angularDistance(Eigen::Quaterniond::Identity()) * 180.0 / M_PI >
              options_.loop_candidate_angle_deg) {
        continue;
      }
      closing.candidates.push_back(*it);
    }
    return closing;
  }

  void MaybeAddKeyframe(const FrameFeatures& current) {
    const Pose3 T = keyframes_.back().T_odom_C.Inverse() * current.T_odom_C;
    if (T.translation().norm() > options_.keyframe_distance_m ||
        T.rotation().angularDistance(Eigen::Quaterniond::Identity()) * 180.0 / M_PI >
            options_.keyframe_angle_deg) {
      AddKeyframe(current);
    }
  }

  void AddKeyframe(const FrameFeatures& frame) {
    keyframes_.push_back(frame);
    while (static_cast<int>(keyframes_.size()) > options_.keyframes) keyframes_.pop_front();
  }

  PinholeCamera camera_;
  OdometryOptions options_;
  cv::Ptr<cv::Feature2D> detector_;
  int norm_ = cv::NORM_HAMMING;
  std::optional<FrameFeatures> reference_;
  std::optional<int64_t> first_t_ns_;  // The first frame's stamp: the RANSAC seeds' origin.
  std::deque<FrameFeatures> keyframes_;
  std::optional<ClosingFrame> closing_;  // The last closing frame, until Prepare() matches it.
  std::vector<RelativePose> closures_;   // Its closures, for the next result.
  int failures_in_a_row_ = 0;
  int successes_ = 0;
};

}  // namespace

std::unique_ptr<RgbdOdometry> MakeFeatureOdometry(const PinholeCamera& camera,
                                                  const OdometryOptions& options) {
  return std::make_unique<FeatureOdometry>(camera, options);
}

}  // namespace mbfuse
