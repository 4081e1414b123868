// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model_tracker/model_tracker.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>
#include <visp3/core/vpImageConvert.h>
#include <visp3/core/vpTrackingException.h>
#include <visp3/mbt/vpMbGenericTracker.h>

#include "depth_gates.h"
#include "hidden_sites.h"
#include "mbfuse/common/statistics.h"
#include "mbfuse/common/stopwatch.h"
#include "mbfuse/model/model_parts.h"
#include "mbfuse/model/polygon_model.h"
#include "mbfuse/model_tracker/pose_from_points.h"
#include "model_edges.h"
#include "model_file.h"
#include "visp_pose.h"
#include "visp_setup.h"

namespace mbfuse {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

double AngleDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b) / kDegToRad;
}

}  // namespace

const char* ToString(TrackStatus status) {
  switch (status) {
    case TrackStatus::kValid:
      return "valid";
    case TrackStatus::kNotInitialized:
      return "not_initialized";
    case TrackStatus::kModelNotInView:
      return "model_not_in_view";
    case TrackStatus::kLost:
      return "lost";
    case TrackStatus::kNonFinitePose:
      return "non_finite_pose";
    case TrackStatus::kTooFewFeatures:
      return "too_few_features";
    case TrackStatus::kProjectionError:
      return "projection_error";
    case TrackStatus::kJump:
      return "jump";
    case TrackStatus::kDegenerate:
      return "degenerate";
    case TrackStatus::kDepthMismatch:
      return "depth_mismatch";
    case TrackStatus::kStaleStart:
      return "stale_start";
    case TrackStatus::kBadInput:
      return "bad_input";
  }
  return "unknown";
}

struct ModelTracker::Impl {
  PinholeCamera camera;
  ModelTrackerOptions options;
  internal::VispTracker tracker;
  std::string color_name;
  vpCameraParameters cam;
  vpImage<unsigned char> image;
  std::vector<vpColVector> cloud;  // Reused: building 307k vpColVectors per frame costs ~10 ms.
  bool cloud_is_holes = false;     // `cloud` is all holes (a frame without depth).
  std::string model_path;
  // Dense depth is on for an object's model, not asked for: the first frame turns it off if the
  // recording has no depth.
  bool depth_for_object = false;
  bool initialized = false;
  bool need_reinit = false;  // The last frame failed: start the next from initFromPose.
  Pose3 last_T_M_C;
  int64_t last_valid_t_ns = 0;  // Of last_T_M_C (or of the initialisation).
  std::deque<double> accepted_errors;
  std::optional<PolygonModel> model;  // Our own copy (not of a .wrl) for visibility at any pose.
  std::optional<internal::FaceOcclusion> occlusion;  // Of `model`'s faces, for the covariance.
  std::unique_ptr<ModelSurface> surface;             // Of `model`'s faces, for the depth check.
  // A building with more than ModelParts::kMinFaces faces: ViSP, the visible length and the
  // covariance see only the part within far_clip_m + kPartMarginM of where it was taken, taken
  // again once the start pose is kPartMarginM from there; so every face within far_clip_m of the
  // camera is in it. ViSP walks every face it holds each frame (2.5 ms for 23 faces, 48 ms for
  // 2,300: benchmarks/README.md, "A bigger building"). The depth check and the hidden sites cast
  // rays into the whole model (`surface`: an index, no cost per face).
  struct Part {
    Eigen::Vector3d center;
    VerticalBand storey;  ///< Taken again when the camera leaves it (stairs).
    PolygonModel model;
    internal::FaceOcclusion occlusion;
  };
  std::optional<Part> part;
  int parts_taken = 0;

  const PolygonModel& Tracked() const { return part ? part->model : *model; }
  const internal::FaceOcclusion& TrackedOcclusion() const {
    return part ? part->occlusion : *occlusion;
  }
  /// Whether the model is big enough to go to ViSP a part at a time.
  bool ByParts() const;
  /// Takes the part around T_M_C when it is due; true when ViSP's tracker was made again (start
  /// it with initFromPose).
  bool UpdatePart(const Pose3& T_M_C);

  void SetImage(const RgbdFrame& frame) {
    cv::Mat gray;
    cv::cvtColor(frame.bgr, gray, cv::COLOR_BGR2GRAY);
    vpImageConvert::convert(gray, image);
    if (!options.use_depth)
      return;
    if (frame.depth_m.empty()) {  // No depth this frame: every point a hole, which ViSP skips.
      const size_t pixels = static_cast<size_t>(image.getWidth()) * image.getHeight();
      if (!cloud_is_holes || cloud.size() != pixels)
        cloud.assign(pixels, vpColVector(3, 0.0));
      cloud_is_holes = true;
      return;
    }
    cloud_is_holes = false;
    const int w = frame.depth_m.cols;
    const int h = frame.depth_m.rows;
    const size_t pixels = static_cast<size_t>(w) * static_cast<size_t>(h);
    if (cloud.size() != pixels)
      cloud.assign(pixels, vpColVector(3, 0.0));
    for (int v = 0; v < h; ++v) {
      const float* row = frame.depth_m.ptr<float>(v);
      for (int u = 0; u < w; ++u) {
        vpColVector& p =
            cloud[static_cast<size_t>(v) * static_cast<size_t>(w) + static_cast<size_t>(u)];
        const double z = row[u] > 0.0f ? row[u] : 0.0;  // ViSP ignores points with z <= 0.
        p[0] = (u - camera.cx) / camera.fx * z;
        p[1] = (v - camera.cy) / camera.fy * z;
        p[2] = z;
      }
    }
  }

  std::map<std::string, const vpImage<unsigned char>*> Images() {
    std::map<std::string, const vpImage<unsigned char>*> images{{color_name, &image}};
    if (options.use_depth)
      images[internal::kDepthCamera] = &image;  // ViSP dereferences every entry.
    return images;
  }

  void StartFrom(const Pose3& T_M_C, bool reinit) {
    const vpHomogeneousMatrix cMo = ToVisp(T_M_C.Inverse());
    if (reinit) {
      tracker->initFromPose(image, cMo);
    } else {
      std::map<std::string, vpHomogeneousMatrix> poses{{color_name, cMo}};
      if (options.use_depth)
        poses[internal::kDepthCamera] = cMo;  // Depth is registered to colour.
      tracker->setPose(Images(), poses);
    }
  }

  void TrackImage() {
    if (!options.use_depth) {
      tracker->track(image);
      return;
    }
    std::map<std::string, const vpImage<unsigned char>*> images{{color_name, &image}};
    std::map<std::string, const std::vector<vpColVector>*> clouds{{internal::kDepthCamera, &cloud}};
    std::map<std::string, unsigned int> widths{{internal::kDepthCamera, image.getWidth()}};
    std::map<std::string, unsigned int> heights{{internal::kDepthCamera, image.getHeight()}};
    tracker->track(images, clouds, widths, heights);
  }

  double VisibleModelLength(const Pose3& T_M_C) {
    if (!model) {
      double length = 0.0;  // A .wrl model: ViSP's projection, right at least at the tracked pose.
      for (const auto& segment : Project(T_M_C)) length += (segment[1] - segment[0]).norm();
      return length;
    }
    return internal::VisibleEdgeLength(Tracked(), camera, options.near_clip_m, T_M_C);
  }

  std::vector<std::array<Eigen::Vector2d, 2>> Project(const Pose3& T_M_C) {
    std::vector<std::array<Eigen::Vector2d, 2>> segments;
    const auto display = tracker->getModelForDisplay(static_cast<unsigned>(camera.width),
                                                     static_cast<unsigned>(camera.height),
                                                     ToVisp(T_M_C.Inverse()),
                                                     cam);
    for (const std::vector<double>& item : display) {
      if (item.size() == 5 && item[0] == 0) {  // A line: {0, i1, j1, i2, j2} (i = row).
        segments.push_back({Eigen::Vector2d(item[2], item[1]), Eigen::Vector2d(item[4], item[3])});
      }
    }
    return segments;
  }

  std::vector<Eigen::Vector2d> Sites() {
    std::vector<Eigen::Vector2d> sites;
    std::map<std::string, std::vector<std::vector<double>>> features;
    tracker->getFeaturesForDisplay(features);
    for (const std::vector<double>& item : features[color_name]) {
      // Moving-edge sites: {0, i, j, state}; state 0 is a site used by the optimisation.
      if (item.size() >= 4 && item[0] == 0 && item[3] == 0)
        sites.emplace_back(item[2], item[1]);
    }
    return sites;
  }

  double MedianDepthAtSites(const RgbdFrame& frame) {
    std::vector<double> depths;
    for (const Eigen::Vector2d& s : Sites()) {
      const int u = static_cast<int>(std::lround(s.x()));
      const int v = static_cast<int>(std::lround(s.y()));
      if (u < 0 || v < 0 || u >= frame.depth_m.cols || v >= frame.depth_m.rows)
        continue;
      const float z = frame.depth_m.at<float>(v, u);
      if (z > 0.0f)
        depths.push_back(z);
    }
    return depths.size() >= 10 ? Percentile(depths, 50) : 2.0;
  }

  /// For models we cannot read ourselves (.wrl): a diagonal guess growing with the depth z of the
  /// tracked edges and with fewer features, axes in C rotated into M.
  Matrix6d HeuristicCovariance(const Pose3& T_M_C, int features, double depth_m) const {
    const double scale = std::sqrt(std::max(1.0, 200.0 / std::max(1.0, 1.0 * features)));
    const double lateral = std::max(options.sigma_position_floor_m, 0.004 * depth_m) * scale;
    const double axial = std::max(options.sigma_position_floor_m, 0.012 * depth_m) * scale;
    const double rotation = std::max(options.sigma_rotation_floor_rad, 0.004) * scale;
    const Eigen::Matrix3d R_M_C = T_M_C.rotation().toRotationMatrix();
    const Eigen::Vector3d variances_C(lateral * lateral, lateral * lateral, axial * axial);
    Matrix6d covariance = Matrix6d::Zero();
    covariance.topLeftCorner<3, 3>() = R_M_C * variances_C.asDiagonal() * R_M_C.transpose();
    covariance.bottomRightCorner<3, 3>() = rotation * rotation * Eigen::Matrix3d::Identity();
    return covariance;
  }

  /// Covariance from the information of the moving-edge sites ViSP matched (model_edges.h),
  /// scaled by their residuals and by options.information_inflation, with floors. nullopt with the
  /// reason when even so a direction stays unconstrained.
  std::optional<Matrix6d> Covariance(const Pose3& T_M_C, TrackResult* result, std::string* why) {
    const internal::SiteInformation information =
        internal::EdgeInformation(Tracked(), TrackedOcclusion(), camera, options, Sites(), T_M_C);
    result->information_sites = information.kept;
    result->hidden_sites = information.hidden;
    result->site_sigma_px = information.sigma_px;
    return internal::EdgeCovariance(information, options, why);
  }
};

ModelTracker::~ModelTracker() = default;

namespace {

/// The diagonal of the model's bounding box, metres.
double ModelSize(const PolygonModel& model) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& p : model.points) box.extend(p);
  return box.isEmpty() ? 0.0 : box.diagonal().norm();
}

constexpr double kPartMarginM = 5.0;

}  // namespace

bool ModelTracker::Impl::ByParts() const {
  return model && static_cast<int>(model->faces.size()) > ModelParts::kMinFaces;
}

bool ModelTracker::Impl::UpdatePart(const Pose3& T_M_C) {
  if (!ByParts())
    return false;
  const Eigen::Vector3d center = T_M_C.translation();
  if (part && (center - part->center).norm() <= kPartMarginM && part->storey.Contains(center.z()))
    return false;
  // The slabs straight above and below the camera hide every face beyond them: the part keeps
  // what lies between (and the slabs themselves). No slab (an object, a roofless model): no band.
  const VerticalBand storey = surface ? StoreyAround(*surface, center) : VerticalBand{};
  PolygonModel near = PartNear(*model, center, options.far_clip_m + kPartMarginM, storey);
  if (near.faces.empty())
    return false;  // Nothing to track here; what it holds projects nothing either.
  internal::FaceOcclusion near_occlusion(near);
  part.emplace(Part{center, storey, std::move(near), std::move(near_occlusion)});
  internal::MakeVispTracker(model_path, model, options, cam, &tracker, &part->model);
  color_name = tracker->getReferenceCameraName();
  ++parts_taken;
  return true;
}

ModelTracker::ModelTracker(const std::string& model_path,
                           const PinholeCamera& camera,
                           const ModelTrackerOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  ValidateCamera(camera, "ModelTracker");
  std::string why;
  if (!options.IsValid(&why))
    throw std::invalid_argument("ModelTrackerOptions: " + why);
  s.camera = camera;
  s.options = options;
  s.cam.initPersProjWithoutDistortion(camera.fx, camera.fy, camera.cx, camera.cy);
  s.model_path = model_path;
  s.model = internal::ReadTrackerModel(model_path);
  if (!s.options.use_depth && s.model && ModelSize(*s.model) <= options.dense_depth_model_size_m) {
    // An object in front of the camera: dense depth (measured to help there, and to lose the
    // track on a building's faces clipped by the image).
    s.options.use_depth = true;
    s.depth_for_object = true;
  }
  if (s.model) {
    try {
      s.occlusion.emplace(*s.model);
      s.surface = std::make_unique<ModelSurface>(*s.model);
    } catch (const std::invalid_argument& e) {  // E.g. no face with an area (found by fuzzing).
      throw std::runtime_error(model_path + ": " + e.what());
    }
  }
  // A big building goes to ViSP a part at a time from the start: its loader takes a minute for
  // 5,750 faces. The first part is around a corner of the model, and InitFromPose takes the one
  // around the camera.
  if (!s.ByParts() ||
      !s.UpdatePart(Pose3(s.model->points.front(), Eigen::Quaterniond::Identity()))) {
    internal::MakeVispTracker(model_path, s.model, s.options, s.cam, &s.tracker);
    s.color_name = s.tracker->getReferenceCameraName();
  }
}

bool ModelTracker::initialized() const { return impl_->initialized; }

bool ModelTracker::uses_depth() const { return impl_->options.use_depth; }

void ModelTracker::InitFromPose(const RgbdFrame& frame, const Pose3& T_M_C) {
  Impl& s = *impl_;
  if (s.depth_for_object && (frame.depth_m.empty() || cv::countNonZero(frame.depth_m) == 0)) {
    // A recording without depth (ViSP's grey sequences, read as all holes): edges alone, not a
    // cloud of holes that ViSP would still walk every frame.
    s.options.use_depth = false;
    internal::MakeVispTracker(s.model_path, s.model, s.options, s.cam, &s.tracker);
    s.color_name = s.tracker->getReferenceCameraName();
    s.depth_for_object = false;
  }
  s.UpdatePart(T_M_C);
  s.SetImage(frame);
  s.tracker->initFromPose(s.image, ToVisp(T_M_C.Inverse()));
  s.last_T_M_C = T_M_C;
  s.last_valid_t_ns = frame.t_ns;
  s.initialized = true;
  s.need_reinit = false;
  s.accepted_errors.clear();
}

Pose3 ModelTracker::InitFromPoints(const RgbdFrame& frame,
                                   const std::vector<Eigen::Vector3d>& points_M,
                                   const std::vector<Eigen::Vector2d>& pixels) {
  Pose3 T_M_C = PoseFromPoints(impl_->camera, points_M, pixels);
  InitFromPose(frame, T_M_C);
  return T_M_C;
}

std::vector<std::array<Eigen::Vector2d, 2>> ModelTracker::ProjectedModel(const Pose3& T_M_C) const {
  return impl_->Project(T_M_C);
}

std::vector<Eigen::Vector2d> ModelTracker::MovingEdgeSites() const { return impl_->Sites(); }

const ModelSurface* ModelTracker::surface() const { return impl_->surface.get(); }

const PolygonModel* ModelTracker::model() const { return impl_->model ? &*impl_->model : nullptr; }

int ModelTracker::tracked_faces() const {
  const Impl& s = *impl_;
  return s.model ? static_cast<int>(s.Tracked().faces.size())
                 : static_cast<int>(s.tracker->getNbPolygon());
}

int ModelTracker::parts_taken() const { return impl_->parts_taken; }

TrackResult ModelTracker::Track(const RgbdFrame& frame, const std::optional<Pose3>& hint_T_M_C) {
  Impl& s = *impl_;
  const ModelTrackerOptions& o = s.options;
  const Stopwatch timer;
  TrackResult result;
  auto finish = [&](TrackStatus status, const std::string& reason) {
    result.status = status;
    result.reason = reason;
    if (status != TrackStatus::kValid)
      s.need_reinit = true;
    result.time_ms = timer.ElapsedMs();
    return result;
  };
  if (!s.initialized)
    return finish(TrackStatus::kNotInitialized, "call InitFromPose or InitFromPoints first");
  if (frame.bgr.type() != CV_8UC3 || frame.bgr.cols != s.camera.width ||
      frame.bgr.rows != s.camera.height ||
      (o.use_depth && !frame.depth_m.empty() &&
       (frame.depth_m.type() != CV_32FC1 || frame.depth_m.size() != frame.bgr.size()))) {
    return finish(TrackStatus::kBadInput, "frame size or type differs from the tracker's camera");
  }
  const Pose3 start = hint_T_M_C.value_or(s.last_T_M_C);
  if (!hint_T_M_C && o.max_unhinted_loss_s > 0.0 &&
      (frame.t_ns - s.last_valid_t_ns) * 1e-9 > o.max_unhinted_loss_s) {
    return finish(TrackStatus::kStaleStart,
                  "no hint, and the last valid pose is " +
                      std::to_string((frame.t_ns - s.last_valid_t_ns) * 1e-9) +
                      " s old: a look-alike place could match; give a hint or initialise again");
  }
  try {
    s.SetImage(frame);
    if (s.UpdatePart(start))
      s.need_reinit = true;
    if (s.VisibleModelLength(start) < o.min_visible_model_px) {
      return finish(TrackStatus::kModelNotInView,
                    "too little of the model projects into the image");
    }
    result.reinitialized = s.need_reinit;
    s.StartFrom(start, s.need_reinit);
    if (s.surface && o.drop_hidden_sites) {
      const internal::HiddenSites sites = internal::DropHiddenSites(
          *s.tracker, s.color_name, *s.surface, s.camera, start, o.hidden_site_margin_m);
      result.culled_sites = sites.dropped;
      if (sites.kept == 0 && sites.dropped > 0)
        return finish(TrackStatus::kModelNotInView,
                      "every model edge in view is behind the model's own faces");
    }
    s.TrackImage();
  } catch (const vpException& e) {
    // ViSP throws vpTrackingException and plain vpException with tracking codes alike.
    return finish(TrackStatus::kLost, e.getStringMessage());
  } catch (const std::exception& e) {
    // ViSP's dense-depth tracker lets std::length_error out on faces clipped to < 3 points
    // (measured on the building model).
    return finish(TrackStatus::kLost, std::string("ViSP failed: ") + e.what());
  }
  const vpHomogeneousMatrix cMo = s.tracker->getPose();
  if (!IsFinite(cMo))
    return finish(TrackStatus::kNonFinitePose, "ViSP returned a non-finite pose");
  const Pose3 T_M_C = FromVisp(cMo).Inverse();
  result.tracked_T_M_C = T_M_C;
  result.edge_features = static_cast<int>(s.tracker->getNbFeaturesEdge());
  result.depth_features = o.use_depth ? static_cast<int>(s.tracker->getNbFeaturesDepthDense()) : 0;
  result.projection_error_deg = s.tracker->getProjectionError();
  std::vector<double> window(s.accepted_errors.begin(), s.accepted_errors.end());
  // A low percentile, so that frames accepted near the margin do not drag the baseline upwards.
  result.baseline_deg = window.size() >= 5 ? Percentile(window, 25) : 0.0;
  if (result.edge_features < o.min_edge_features) {
    return finish(TrackStatus::kTooFewFeatures,
                  std::to_string(result.edge_features) + " moving edges");
  }
  const bool above_ceiling = result.projection_error_deg > o.max_projection_error_deg;
  const bool above_baseline =
      window.size() >= 5 &&
      result.projection_error_deg > result.baseline_deg + o.projection_error_margin_deg;
  if (above_ceiling || above_baseline) {
    return finish(TrackStatus::kProjectionError,
                  std::to_string(result.projection_error_deg) + " deg (baseline " +
                      std::to_string(result.baseline_deg) + ")");
  }
  const double jump_m = (T_M_C.translation() - start.translation()).norm();
  const double jump_deg = AngleDeg(T_M_C.rotation(), start.rotation());
  const bool hinted = hint_T_M_C.has_value();
  if (jump_m > (hinted ? o.max_jump_m : o.max_unhinted_jump_m) ||
      jump_deg > (hinted ? o.max_jump_deg : o.max_unhinted_jump_deg)) {
    return finish(
        TrackStatus::kJump,
        std::to_string(jump_m) + " m / " + std::to_string(jump_deg) + " deg from the start pose");
  }
  if (s.surface) {
    const std::optional<std::string> mismatch =
        internal::DepthMismatch(*s.surface, frame, s.camera, T_M_C, hinted, o.depth_check, &result);
    if (mismatch)
      return finish(TrackStatus::kDepthMismatch, *mismatch);
  }
  s.accepted_errors.push_back(result.projection_error_deg);
  while (static_cast<int>(s.accepted_errors.size()) > o.baseline_frames)
    s.accepted_errors.pop_front();
  s.last_T_M_C = T_M_C;
  s.last_valid_t_ns = frame.t_ns;
  s.need_reinit = false;
  AbsolutePose pose;
  if (s.model) {
    std::string why;
    const std::optional<Matrix6d> covariance = s.Covariance(T_M_C, &result, &why);
    if (!covariance)
      return finish(TrackStatus::kDegenerate, why);
    pose.covariance = *covariance;
  } else {
    pose.covariance =
        s.HeuristicCovariance(T_M_C, result.edge_features, s.MedianDepthAtSites(frame));
  }
  pose.t_ns = frame.t_ns;
  pose.T_M_C = T_M_C;
  pose.quality = std::max(0.0, 1.0 - result.projection_error_deg / 45.0);
  result.pose = pose;
  return finish(TrackStatus::kValid, "");
}

}  // namespace mbfuse
