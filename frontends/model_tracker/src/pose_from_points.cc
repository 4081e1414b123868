// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model_tracker/pose_from_points.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>

namespace mbfuse {
namespace {

std::string Count(size_t n) { return std::to_string(n); }

// Points spread along a line (or all in one spot) leave the rotation about that line free.
void RequireSpread(const std::vector<Eigen::Vector3d>& points_M) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points_M) mean += p;
  mean /= static_cast<double>(points_M.size());
  Eigen::MatrixXd centred(points_M.size(), 3);
  for (size_t i = 0; i < points_M.size(); ++i)
    centred.row(static_cast<Eigen::Index>(i)) = (points_M[i] - mean).transpose();
  const Eigen::Vector3d s = Eigen::JacobiSVD<Eigen::MatrixXd>(centred).singularValues();
  if (!(s[0] > 1e-9) || s[1] < 1e-3 * s[0])
    throw std::invalid_argument(
        "PoseFromPoints: the 3D points are collinear or repeated; click "
        "at least 4 points that span a plane");
}

}  // namespace

Pose3 PoseFromPoints(const PinholeCamera& camera,
                     const std::vector<Eigen::Vector3d>& points_M,
                     const std::vector<Eigen::Vector2d>& pixels,
                     double max_rms_px) {
  if (points_M.size() < 4 || points_M.size() != pixels.size()) {
    throw std::invalid_argument(
        "PoseFromPoints: need at least 4 3D points with one pixel each (got " +
        Count(points_M.size()) + " points and " + Count(pixels.size()) + " pixels)");
  }
  for (size_t i = 0; i < points_M.size(); ++i) {
    if (!points_M[i].allFinite() || !pixels[i].allFinite())
      throw std::invalid_argument("PoseFromPoints: point " + Count(i) + " is not finite");
  }
  RequireSpread(points_M);
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (size_t i = 0; i < points_M.size(); ++i) {
    object.emplace_back(points_M[i].x(), points_M[i].y(), points_M[i].z());
    image.emplace_back(pixels[i].x(), pixels[i].y());
  }
  const cv::Mat K =
      (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  cv::Mat rvec, tvec;
  bool solved = false;
  try {
    solved = cv::solvePnP(object, image, K, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_SQPNP);
    if (solved)
      cv::solvePnPRefineLM(object, image, K, cv::noArray(), rvec, tvec);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(std::string("PoseFromPoints: OpenCV found no pose: ") + e.what());
  }
  if (!solved || !cv::checkRange(rvec) || !cv::checkRange(tvec))
    throw std::runtime_error("PoseFromPoints: no pose fits the given points");
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d R_C_M;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R_C_M(r, c) = R.at<double>(r, c);
  }
  const Eigen::Vector3d t_C_M(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  double squared = 0.0;
  for (size_t i = 0; i < points_M.size(); ++i) {
    const Eigen::Vector3d p_C = R_C_M * points_M[i] + t_C_M;
    if (!(p_C.z() > 0.0)) {
      throw std::runtime_error("PoseFromPoints: the best pose puts point " + Count(i) +
                               " behind the camera; are the pixels in the order of the points?");
    }
    squared += (camera.Project(p_C) - pixels[i]).squaredNorm();
  }
  const double rms_px = std::sqrt(squared / static_cast<double>(points_M.size()));
  if (!(rms_px <= max_rms_px)) {
    throw std::runtime_error("PoseFromPoints: no pose fits the points: the best one is " +
                             std::to_string(rms_px) + " px off (root mean square; limit " +
                             std::to_string(max_rms_px) +
                             " px); are the pixels in the order of the points?");
  }
  return Pose3(t_C_M, Eigen::Quaterniond(R_C_M).normalized()).Inverse();
}

}  // namespace mbfuse
