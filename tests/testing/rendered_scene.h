// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>

#include "mbfuse/io/frame_source.h"
#include "mbfuse/sim/building.h"
#include "mbfuse/sim/renderer.h"
#include "mbfuse/sim/scenario.h"

namespace mbfuse::testing {

/// The synthetic building and its Kinect-like renderer, for tests that need RGB-D frames.
class RenderedScene {
 public:
  RenderedScene()
      : building_(MakeBuilding()), renderer_(building_, KinectCamera(), RenderOptions{}) {}

  /// A frame seen from T_M_C at t_ns, with noise seeded by the stamp.
  RgbdFrame Frame(const Pose3& T_M_C, int64_t t_ns) const {
    const RenderedFrame r = renderer_.Render(T_M_C, static_cast<uint64_t>(t_ns / 1000 + 7));
    RgbdFrame frame;
    frame.t_ns = t_ns;
    frame.bgr = r.bgr;
    frame.depth_m = r.depth_m;
    frame.camera = renderer_.camera();
    return frame;
  }
  const Building& building() const { return building_; }

 private:
  Building building_;
  Renderer renderer_;
};

}  // namespace mbfuse::testing
