// SPDX-License-Identifier: BSD-3-Clause
// The pipeline on a live OpenNI2 sensor (Kinect, Xtion, Structure), as the paper used it.
//   openni2_live MODEL.cao INIT_POSE.txt [URI]
// INIT_POSE.txt holds the camera pose T_M_C at start as "tx ty tz qx qy qz qw"; URI is "" for the
// first device, a .oni file, or "Dummy" (OpenNI2's test device). Stops after 300 frames.
#include <cstdio>
#include <exception>
#include <fstream>

#include "mbfuse/io/openni2_source.h"
#include "mbfuse/pipeline/pipeline.h"

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s MODEL.cao INIT_POSE.txt [URI]\n", argv[0]);
    return 2;
  }
  try {
    std::ifstream pose_file(argv[2]);
    double v[7];
    for (double& x : v) {
      if (!(pose_file >> x))
        throw std::runtime_error(std::string(argv[2]) + ": expected tx ty tz qx qy qz qw");
    }
    const mbfuse::Pose3 T_M_C0(Eigen::Vector3d(v[0], v[1], v[2]),
                               Eigen::Quaterniond(v[6], v[3], v[4], v[5]).normalized());
    mbfuse::OpenNI2Source sensor({argc > 3 ? argv[3] : "", 2000});  // Throws "no device connected".
    std::printf("%s\n", sensor.description().c_str());
    mbfuse::Pipeline pipeline(argv[1], sensor.camera(), mbfuse::PipelineOptions{});
    pipeline.SetInitialization(mbfuse::InitMode::kPose, {}, {}, T_M_C0);
    for (int i = 0; i < 300; ++i) {
      const mbfuse::FrameResult r = sensor.Next();
      if (r.status == mbfuse::FrameStatus::kEnd)
        break;
      if (r.status == mbfuse::FrameStatus::kSkipped)
        continue;
      const mbfuse::PipelineFrame out = pipeline.Process(r.frame);
      if (out.estimate) {
        const auto& p = out.estimate->T_M_C.translation();
        std::printf("frame %d: (%.3f, %.3f, %.3f) m, tracker %s\n",
                    i,
                    p.x(),
                    p.y(),
                    p.z(),
                    mbfuse::ToString(out.track.status));
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "openni2_live: %s\n", e.what());
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
