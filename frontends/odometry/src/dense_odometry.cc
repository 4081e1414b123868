// SPDX-License-Identifier: BSD-3-Clause
// OpenCV contrib's dense RGB-D odometry (Steinbruecker et al. photometric, KinectFusion ICP), for
// comparison with the feature pipeline.
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd.hpp>

#include "mbfuse/common/stopwatch.h"
#include "mbfuse/odometry/rgbd_odometry.h"

namespace mbfuse {
namespace {

class DenseOdometry final : public RgbdOdometry {
 public:
  DenseOdometry(const PinholeCamera& camera,
                const std::string& kind,
                double sigma_m,
                double sigma_rad)
      : camera_(camera) {
    ValidateCamera(camera, "DenseOdometry");
    const cv::Mat K =
        (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
    const char* names[][2] = {
        {"rgbd", "RgbdOdometry"}, {"icp", "ICPOdometry"}, {"rgbd_icp", "RgbdICPOdometry"}};
    for (const auto& name : names) {
      if (kind == name[0])
        odometry_ = cv::rgbd::Odometry::create(name[1]);
    }
    if (odometry_.empty()) {
      throw std::invalid_argument("dense odometry must be 'rgbd', 'icp' or 'rgbd_icp', not '" +
                                  kind + "'");
    }
    odometry_->setCameraMatrix(K);
    covariance_ = Matrix6d::Zero();
    covariance_.diagonal() << Eigen::Vector3d::Constant(sigma_m * sigma_m),
        Eigen::Vector3d::Constant(sigma_rad * sigma_rad);
  }

  OdometryResult Process(const RgbdFrame& frame) override {
    const Stopwatch timer;
    OdometryResult result;
    cv::Mat gray;
    cv::cvtColor(frame.bgr, gray, cv::COLOR_BGR2GRAY);
    cv::Mat depth = frame.depth_m.clone();
    depth.setTo(std::numeric_limits<float>::quiet_NaN(), depth == 0);  // OpenCV's "no depth".
    if (previous_gray_.empty()) {
      result.failure = "first frame";
    } else {
      cv::Mat Rt;
      bool ok = false;
      try {
        ok = odometry_->compute(
            previous_gray_, previous_depth_, cv::Mat(), gray, depth, cv::Mat(), Rt);
      } catch (const cv::Exception& e) {
        result.failure = std::string("OpenCV: ") + e.what();
      }
      if (ok) {
        // Rt maps the previous frame into the current one: p_cur = Rt p_prev.
        Eigen::Matrix3d R;
        Eigen::Vector3d t;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) R(r, c) = Rt.at<double>(r, c);
          t[r] = Rt.at<double>(r, 3);
        }
        const Pose3 T_cur_prev(t, Eigen::Quaterniond(R).normalized());
        result.odometry =
            RelativePose{previous_t_ns_, frame.t_ns, T_cur_prev.Inverse(), covariance_};
      } else if (result.failure.empty()) {
        result.failure = "OpenCV odometry did not converge";
      }
    }
    if (result.odometry || previous_gray_.empty()) {
      previous_gray_ = gray;
      previous_depth_ = depth;
      previous_t_ns_ = frame.t_ns;
    }
    result.time_ms = timer.ElapsedMs();
    return result;
  }

 private:
  PinholeCamera camera_;
  cv::Ptr<cv::rgbd::Odometry> odometry_;
  Matrix6d covariance_;
  cv::Mat previous_gray_;
  cv::Mat previous_depth_;
  int64_t previous_t_ns_ = 0;
};

}  // namespace

std::unique_ptr<RgbdOdometry> MakeDenseOdometry(const PinholeCamera& camera,
                                                const std::string& kind,
                                                double sigma_m,
                                                double sigma_rad) {
  return std::make_unique<DenseOdometry>(camera, kind, sigma_m, sigma_rad);
}

}  // namespace mbfuse
