// SPDX-License-Identifier: BSD-3-Clause
#include "visp_setup.h"

#include <cmath>
#include <stdexcept>

#include "model_file.h"
#include "vrml_check.h"

namespace mbfuse::internal {

void VispTrackerDelete::operator()(vpMbGenericTracker* tracker) const {
  const std::unique_lock<std::mutex> coin = LockCoin();
  delete tracker;
}

void MakeVispTracker(const std::string& model_path,
                     const std::optional<PolygonModel>& model,
                     const ModelTrackerOptions& options,
                     const vpCameraParameters& cam,
                     VispTracker* made,
                     const PolygonModel* part) {
  int color_type = vpMbGenericTracker::EDGE_TRACKER;
  if (options.use_klt)
    color_type |= vpMbGenericTracker::KLT_TRACKER;
  if (options.use_depth) {
    made->reset(new vpMbGenericTracker(
        std::vector<int>{color_type, vpMbGenericTracker::DEPTH_DENSE_TRACKER}));
  } else {
    made->reset(new vpMbGenericTracker(1, color_type));
  }
  vpMbGenericTracker& t = **made;
  if (options.use_depth) {
    t.setCameraParameters(cam, cam);
    t.setCameraTransformationMatrix(kDepthCamera, vpHomogeneousMatrix());  // Registered depth.
    t.setDepthDenseSamplingStep(static_cast<unsigned>(options.depth_sampling_step_px),
                                static_cast<unsigned>(options.depth_sampling_step_px));
  } else {
    t.setCameraParameters(cam);
  }
  vpMe me;
  me.setMaskSize(static_cast<unsigned>(options.me_mask_size));
  me.setMaskNumber(static_cast<unsigned>(options.me_mask_number));
  me.setRange(static_cast<unsigned>(options.me_range_px));
  me.setThreshold(options.me_threshold);
  me.setMu1(options.me_mu1);
  me.setMu2(options.me_mu2);
  me.setSampleStep(options.me_sample_step_px);
  t.setMovingEdge(me);
  t.setAngleAppear(options.angle_appear_deg * (M_PI / 180.0));
  t.setAngleDisappear(options.angle_disappear_deg * (M_PI / 180.0));
  t.setGoodMovingEdgesRatioThreshold(options.good_moving_edges_ratio);
  t.setScanLineVisibilityTest(options.scanline_visibility);
  t.setProjectionErrorComputation(true);
  t.setDisplayFeatures(
      true);  // Keeps the moving-edge sites for MovingEdgeSites() and the depth lookup.
  if (part != nullptr)
    internal::LoadModel(*part, &t);
  else
    internal::LoadModelFile(model_path, model, &t);
  if (t.getNbPolygon() == 0)
    throw std::runtime_error(model_path + ": the model has no faces");
  // setClipping overwrites the flags that the near/far setters OR in, so it comes last.
  if (options.clipping) {
    t.setNearClippingDistance(options.near_clip_m);
    t.setFarClippingDistance(options.far_clip_m);
    if (options.fov_clipping)
      t.setClipping(t.getClipping() | vpPolygon3D::FOV_CLIPPING);
  }
}

}  // namespace mbfuse::internal
