// SPDX-License-Identifier: BSD-3-Clause
#include "depth_gates.h"

#include "mbfuse/depth_model/depth_alignment.h"

namespace mbfuse::internal {

std::optional<std::string> DepthMismatch(const ModelSurface& surface,
                                         const RgbdFrame& frame,
                                         const PinholeCamera& camera,
                                         const Pose3& T_M_C,
                                         bool hinted,
                                         const DepthCheckOptions& options,
                                         TrackResult* result) {
  if (!options.enabled || frame.depth_m.type() != CV_32FC1 ||
      frame.depth_m.size() != frame.bgr.size())
    return std::nullopt;
  const DepthAgreement& depth = result->depth =
      CheckDepth(surface, frame.depth_m, camera, T_M_C, options);
  if (!depth.checked(options))
    return std::nullopt;
  if (depth.score() < options.min_agreement) {
    return std::to_string(depth.agree) + " of " + std::to_string(depth.compared) +
           " depth rays agree with the model (" + std::to_string(depth.nearer) + " nearer, " +
           std::to_string(depth.farther) + " beyond it)";
  }
  if (hinted || !(options.unhinted_max_correction_m > 0.0))
    return std::nullopt;
  DepthAlignmentOptions alignment;
  alignment.noise = options.noise;
  // This alignment measures how far the depth moves the pose, however well it fits.
  alignment.max_rms_sigmas = 0.0;  // Not checked.
  alignment.min_model_share = 0.0;
  const DepthAlignment aligned = AlignDepthToModel(
      surface, frame.depth_m, camera, T_M_C, alignment, 2.0 * options.unhinted_max_correction_m);
  if (!aligned.ok)
    return std::nullopt;
  result->depth_correction_m = (aligned.T_M_C.translation() - T_M_C.translation()).norm();
  result->depth_correction_deg =
      aligned.T_M_C.rotation().angularDistance(T_M_C.rotation()) * 180.0 / M_PI;
  if (result->depth_correction_m > options.unhinted_max_correction_m ||
      result->depth_correction_deg > options.unhinted_max_correction_deg) {
    return "the depth, aligned to the model, moves the pose " +
           std::to_string(result->depth_correction_m) + " m / " +
           std::to_string(result->depth_correction_deg) + " deg";
  }
  return std::nullopt;
}

}  // namespace mbfuse::internal
