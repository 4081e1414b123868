// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/runner/config.h"

#include <functional>
#include <map>
#include <optional>
#include <stdexcept>

#include "mbfuse/geometry/yaml_file.h"

namespace mbfuse {
namespace {

using Setter = std::function<void(const YAML::Node&)>;

Setter Number(double* target) {
  return [target](const YAML::Node& n) {
    const std::optional<double> value = YamlNumber(n);
    if (!value)
      throw std::invalid_argument("expected a finite number");
    *target = *value;
  };
}
Setter Integer(int* target) {
  return [target](const YAML::Node& n) {
    const std::optional<int> value = YamlInteger(n);
    if (!value)
      throw std::invalid_argument("expected an integer");
    *target = *value;
  };
}
Setter Flag(bool* target) {
  return [target](const YAML::Node& n) {
    const std::optional<int> value = YamlInteger(n);
    if (!value || (*value != 0 && *value != 1))
      throw std::invalid_argument("expected 0 or 1");
    *target = *value != 0;
  };
}
Setter Text(std::string* target) {
  return [target](const YAML::Node& n) {
    if (!n.IsScalar())
      throw std::invalid_argument("expected a string");
    *target = n.Scalar();
  };
}

Setter Mode(FusionMode* target) {
  return [target](const YAML::Node& n) {
    const std::optional<FusionMode> mode =
        n.IsScalar() ? ParseFusionMode(n.Scalar()) : std::nullopt;
    if (!mode)
      throw std::invalid_argument("expected one of " + FusionModeNames());
    *target = *mode;
  };
}

}  // namespace

void ReadPipelineConfig(const std::string& path, RunOptions* options) {
  const YAML::Node root = ReadYamlFile(path, "pipeline config");
  PipelineOptions& p = options->pipeline;
  std::string init;
  const std::map<std::string, std::map<std::string, Setter>> sections = {
      {"",
       {{"mode", Mode(&p.mode)},
        {"init", Text(&init)},
        {"tracker_every_n_frames", Integer(&p.tracker_every_n_frames)},
        {"motion_prior_sigma_m_per_s", Number(&p.motion_prior.sigma_m_per_s)},
        {"motion_prior_sigma_rad_per_s", Number(&p.motion_prior.sigma_rad_per_s)},
        {"motion_prior_baseline_s", Number(&p.motion_prior.baseline_s)},
        {"absolute_covariance_scale", Number(&p.absolute_covariance_scale)}}},
      {"threads",
       {{"concurrent", Flag(&p.concurrent)},
        {"read_ahead_frames", Integer(&options->read_ahead_frames)}}},
      {"depth_alignment",
       {{"enabled", Flag(&p.depth_alignment.enabled)},
        {"with_tracker", Flag(&p.depth_alignment_with_tracker)},
        {"information_scale", Number(&p.depth_alignment.information_scale)},
        {"max_sigma", Number(&p.depth_alignment.max_sigma)},
        {"sigma_position_floor_m", Number(&p.depth_alignment.sigma_position_floor_m)},
        {"sigma_rotation_floor_rad", Number(&p.depth_alignment.sigma_rotation_floor_rad)}}},
      {"relocalization",
       {{"enabled", Flag(&p.relocalization.enabled)},
        {"after_lost_s", Number(&p.relocalization.after_lost_s)},
        {"max_position_sigma_m", Number(&p.relocalization.max_position_sigma_m)},
        {"region_sigmas", Number(&p.relocalization.region_sigmas)},
        {"kidnap_quantile", Number(&p.relocalization.kidnap_quantile)}}},
      {"fuser",
       {{"gate_quantile", Number(&p.fuser.gate_quantile)},
        {"fused_timeout_s", Number(&p.fuser.fused_timeout_s)}}},
      {"smoother",
       {{"window_size", Integer(&p.smoother.window_size)},
        {"window_duration_s", Number(&p.smoother.window_duration_s)},
        {"huber_threshold", Number(&p.smoother.huber_threshold)}}},
      {"odometry",
       {{"features", Text(&p.odometry.features)},
        {"max_features", Integer(&p.odometry.max_features)},
        {"ratio", Number(&p.odometry.ratio)},
        {"min_inliers", Integer(&p.odometry.min_inliers)},
        {"covariance_inflation", Number(&p.odometry.covariance_inflation)},
        {"keyframes", Integer(&p.odometry.keyframes)},
        {"loop_every_n_frames", Integer(&p.odometry.loop_every_n_frames)},
        {"max_loop_candidates", Integer(&p.odometry.max_loop_candidates)}}},
      {"tracker",
       {{"use_depth", Flag(&p.tracker.use_depth)},
        {"use_klt", Flag(&p.tracker.use_klt)},
        {"scanline_visibility", Flag(&p.tracker.scanline_visibility)},
        {"near_clip_m", Number(&p.tracker.near_clip_m)},
        {"far_clip_m", Number(&p.tracker.far_clip_m)},
        {"me_range_px", Integer(&p.tracker.me_range_px)},
        {"me_threshold", Number(&p.tracker.me_threshold)},
        {"max_projection_error_deg", Number(&p.tracker.max_projection_error_deg)},
        {"projection_error_margin_deg", Number(&p.tracker.projection_error_margin_deg)},
        {"max_jump_m", Number(&p.tracker.max_jump_m)},
        {"max_jump_deg", Number(&p.tracker.max_jump_deg)},
        {"information_inflation", Number(&p.tracker.information_inflation)},
        {"site_match_px", Number(&p.tracker.site_match_px)},
        {"min_site_sigma_px", Number(&p.tracker.min_site_sigma_px)},
        {"site_correlation", Number(&p.tracker.site_correlation)},
        {"sigma_position_floor_m", Number(&p.tracker.sigma_position_floor_m)},
        {"sigma_rotation_floor_rad", Number(&p.tracker.sigma_rotation_floor_rad)},
        {"depth_check", Flag(&p.tracker.depth_check.enabled)},
        {"depth_min_agreement", Number(&p.tracker.depth_check.min_agreement)}}},
  };
  auto apply = [&](const std::string& section, const YAML::Node& node) {
    if (node.IsNull())
      return;  // An empty file or section sets nothing.
    if (!node.IsMap())
      throw std::runtime_error(path + ": '" + section + "' must hold 'key: value' lines");
    for (const auto& entry : node) {
      const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : std::string();
      const std::string where = section.empty() ? key : section + "." + key;
      if (section.empty() && !key.empty() && sections.count(key))
        continue;  // A section: handled below.
      const auto& setters = sections.at(section);
      const auto it = setters.find(key);
      if (it == setters.end())
        throw std::runtime_error(path + ": unknown key '" + where + "'");
      try {
        it->second(entry.second);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(path + ": '" + where + "': " + e.what());
      }
    }
  };
  apply("", root);
  for (const auto& [section, setters] : sections) {
    if (!section.empty() && root.IsMap() && root[section])
      apply(section, root[section]);
  }
  if (!init.empty()) {
    try {
      options->init = ParseInitMode(init);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(path + ": " + e.what());
    }
  }
}

void MergePipelineConfig(const std::string& path,
                         const CommandLineSettings& set,
                         RunOptions* options) {
  if (path.empty())
    return;
  const RunOptions command_line = *options;
  ReadPipelineConfig(path, options);
  if (set.mode)
    options->pipeline.mode = command_line.pipeline.mode;
  if (set.tracker_every_n_frames) {
    options->pipeline.tracker_every_n_frames = command_line.pipeline.tracker_every_n_frames;
  }
  if (set.window_size)
    options->pipeline.smoother.window_size = command_line.pipeline.smoother.window_size;
}

}  // namespace mbfuse
