// SPDX-License-Identifier: BSD-3-Clause
#include "node_parameters.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "mbfuse/estimator/chi_squared.h"
#include "mbfuse/runner/config.h"
#include "mbfuse/runner/option_table.h"

namespace mbfuse::ros_bridge {
namespace {

// A pose parameter [x y z qx qy qz qw]; throws naming it when it is not seven finite numbers.
Pose3 ReadPose(const ros::NodeHandle& nh, const std::string& name, const Pose3& fallback) {
  std::vector<double> v;
  if (!nh.getParam(name, v))
    return fallback;
  const bool finite = std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  if (v.size() != 7 || !finite || Eigen::Vector4d(v[3], v[4], v[5], v[6]).norm() < 1e-9) {
    throw std::runtime_error("~" + name + ": expected [x, y, z, qx, qy, qz, qw] (metres, unit " +
                             "quaternion), got " + std::to_string(v.size()) + " values");
  }
  return Pose3(Eigen::Vector3d(v[0], v[1], v[2]),
               Eigen::Quaterniond(v[6], v[3], v[4], v[5]).normalized());
}

// A declared option from the parameter server: whatever XML-RPC type it came as, its text, read by
// the option's own parser.
void SetFromParameter(const ros::NodeHandle& nh,
                      const std::string& name,
                      const std::string& key,
                      RunOptions* options) {
  XmlRpc::XmlRpcValue value;
  nh.getParam(name, value);
  std::string text;
  switch (value.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      text = static_cast<bool>(value) ? "1" : "0";
      break;
    case XmlRpc::XmlRpcValue::TypeInt:
      text = std::to_string(static_cast<int>(value));
      break;
    case XmlRpc::XmlRpcValue::TypeDouble: {
      char number[32];
      std::snprintf(number, sizeof(number), "%.17g", static_cast<double>(value));
      text = number;
      break;
    }
    case XmlRpc::XmlRpcValue::TypeString:
      text = static_cast<std::string>(value);
      break;
    default:
      throw std::runtime_error("~" + name + ": expected a number, a bool or a string");
  }
  try {
    SetOption(key, text, options);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("~" + name + ": " + e.what());
  }
}

// ~imu0's calibration into the fuser's options (both inputs: the pipeline's fuser too).
void ReadImuParameters(const ros::NodeHandle& nh, NodeParameters* p) {
  if (!UsesImu(p->run.pipeline.mode))
    throw std::runtime_error(std::string("~imu0: mode ") + ToString(p->run.pipeline.mode) +
                             " does not use an IMU (ekf, smoothing and batch do)");
  const std::string path = nh.param<std::string>("imu0_calibration", "");
  if (path.empty() || !std::filesystem::exists(path))
    throw std::runtime_error("~imu0_calibration: '" + path +
                             "': no such file (Kalibr's imu.yaml: noise densities, random walks, "
                             "T_cam_imu, timeshift_cam_imu)");
  p->run.pipeline.fuser.imu =
      WithImuCalibration(p->run.pipeline.fuser.imu, ReadImuCalibration(path));
}

}  // namespace

NodeParameters ReadNodeParameters(const ros::NodeHandle& nh) {
  NodeParameters p;
  const std::string input = nh.param<std::string>("input", "images");
  if (input == "images")
    p.input = NodeParameters::Input::kImages;
  else if (input == "measurements")
    p.input = NodeParameters::Input::kMeasurements;
  else
    throw std::runtime_error("~input: '" + input + "' (images, measurements)");

  // ~pose0 comes from a source the node does not know: its errors are independent, as
  // robot_localization takes them, unless the config or ~fuser/absolute_correlation_time_s says
  // otherwise (the node's own tracker keeps the pipeline's measured correlation).
  if (p.input == NodeParameters::Input::kMeasurements)
    p.run.pipeline.fuser.absolute_correlation_time_s = 0.0;

  // The pipeline.yaml first, the parameters over it.
  const std::string config = nh.param<std::string>("config", "");
  if (!config.empty())
    ReadPipelineConfig(config, &p.run);
  if (nh.hasParam("mode")) {
    const std::string mode = nh.param<std::string>("mode", "");
    const std::optional<FusionMode> parsed = ParseFusionMode(mode);
    if (!parsed)
      throw std::runtime_error("~mode: '" + mode + "' (" + FusionModeNames() + ")");
    p.run.pipeline.mode = *parsed;
  }
  if (nh.hasParam("window_size"))
    p.run.pipeline.smoother.window_size = nh.param<int>("window_size", 90);

  nh.param<std::string>("map_frame", p.frames.map, "map");
  nh.param<std::string>("odom_frame", p.frames.odom, "odom");
  nh.param<std::string>("base_link_frame", p.frames.base_link, "base_link");
  nh.param<std::string>("camera_frame", p.frames.camera, "camera_rgb_optical_frame");
  nh.param<bool>("publish_tf", p.publish_tf, true);
  nh.param<double>("transform_time_offset", p.transform_time_offset_s, 0.0);
  nh.param<double>("transform_timeout", p.transform_timeout_s, 0.0);
  nh.param<bool>("smooth_lagged_data", p.smooth_lagged_data, true);
  nh.param<int>("queue_size", p.queue_size, 2);
  if (p.queue_size < 1)
    throw std::runtime_error("~queue_size: must be at least 1");
  nh.param<double>("diagnostics_period", p.diagnostics_period_s, 1.0);
  if (!(p.diagnostics_period_s > 0.0))
    throw std::runtime_error("~diagnostics_period: must be positive seconds");
  // robot_localization's history_length is how far back lagged data is fused.
  if (nh.hasParam("history_length")) {
    const double history = nh.param<double>("history_length", 0.0);
    if (!(history > 0.0))
      throw std::runtime_error("~history_length: must be positive seconds");
    p.run.pipeline.fuser.history_s = history;
    p.run.pipeline.smoother.window_duration_s = history;
  }
  // robot_localization gates by Mahalanobis distance; the fuser by a chi-squared quantile.
  if (nh.hasParam("pose0_rejection_threshold")) {
    const double d = nh.param<double>("pose0_rejection_threshold", 0.0);
    if (!(d > 0.0))
      throw std::runtime_error("~pose0_rejection_threshold: must be a positive distance");
    p.run.pipeline.fuser.gate_quantile = ChiSquaredCdf(6, d * d);
  }
  p.T_B_C = ReadPose(nh, "base_link_to_camera", Pose3());
  p.run.pipeline.fuser.T_B_C = p.T_B_C;
  // A node runs for hours: only Latest() is read, so nothing needs every past estimate.
  p.run.pipeline.fuser.keep_trajectory = false;
  // Then any declared option as ~section/key (docs/executables.md, "Every option"), over all of
  // the above; ~mode and ~init are the node's own (its init also takes "pose").
  for (const OptionDeclaration& d : OptionTable()) {
    if (d.key == "mode" || d.key == "init")
      continue;
    std::string name = d.key;
    std::replace(name.begin(), name.end(), '.', '/');
    if (nh.hasParam(name))
      SetFromParameter(nh, name, d.key, &p.run);
  }
  p.config_out = nh.param<std::string>("print_config", "");

  p.odom_topic = nh.param<std::string>("odom0", "odom0");
  p.pose_topic = nh.param<std::string>("pose0", "pose0");
  if (p.input == NodeParameters::Input::kMeasurements &&
      !nh.param<bool>("odom0_differential", true)) {
    throw std::runtime_error(
        "~odom0_differential: false is not supported: the fuser takes "
        "odometry as relative motion (robot_localization's differential)");
  }

  p.imu_topic = nh.param<std::string>("imu0", "");
  p.imu_frame = nh.param<std::string>("imu0_frame", "");
  if (!p.imu_topic.empty())
    ReadImuParameters(nh, &p);

  if (p.input == NodeParameters::Input::kImages) {
    p.run.model_path = nh.param<std::string>("model", "");
    if (p.run.model_path.empty() || !std::filesystem::exists(p.run.model_path))
      throw std::runtime_error("~model: '" + p.run.model_path +
                               "': no such model (.cao, .wrl, .ifc, .gltf, .glb, .obj or .ply)");
    const std::string init = nh.param<std::string>("init", "points");
    const std::string model_dir = std::filesystem::path(p.run.model_path).parent_path().string();
    if (init == "points") {
      p.run.init = InitMode::kPoints;
      p.init_file = nh.param<std::string>("init_file", model_dir + "/door.init");
      p.clicks_file = nh.param<std::string>("clicks_file", model_dir + "/door.2d.txt");
      for (const std::string& file : {p.init_file, p.clicks_file}) {
        if (!std::filesystem::exists(file))
          throw std::runtime_error("~init points: " + file +
                                   ": no such file (~init_file, ~clicks_file)");
      }
    } else if (init == "pose") {
      if (!nh.hasParam("initial_pose"))
        throw std::runtime_error("~init pose needs ~initial_pose [x, y, z, qx, qy, qz, qw]");
      p.run.init = InitMode::kPose;
      p.initial_pose = ReadPose(nh, "initial_pose", Pose3());
    } else {
      throw std::runtime_error("~init: '" + init + "' (points, pose)");
    }
  }
  return p;
}

}  // namespace mbfuse::ros_bridge
