// SPDX-License-Identifier: BSD-3-Clause
// The pipeline inside a user's own loop: frames in, fused model-frame poses out.
//   embed_pipeline SEQUENCE_FOLDER   (an mbfuse_gen output, or a TUM folder with model/)
#include <cstdio>
#include <exception>

#include "mbfuse/io/tum_sequence.h"
#include "mbfuse/model/polygon_model.h"
#include "mbfuse/pipeline/pipeline.h"

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SEQUENCE_FOLDER\n", argv[0]);
    return 2;
  }
  try {
    const std::string folder = argv[1];
    mbfuse::TumSequence frames(folder);  // Any mbfuse::FrameSource works the same way.
    mbfuse::PipelineOptions options;     // mode "smoothing"; see config/pipeline.yaml.
    mbfuse::Pipeline pipeline(folder + "/model/building.cao", frames.camera(), options);
    pipeline.SetInitialization(mbfuse::InitMode::kPoints,
                               mbfuse::ReadVispInitFile(folder + "/model/door.init"),
                               mbfuse::ReadImagePoints(folder + "/model/door.2d.txt"));
    for (mbfuse::FrameResult r = frames.Next(); r.status != mbfuse::FrameStatus::kEnd;
         r = frames.Next()) {
      if (r.status == mbfuse::FrameStatus::kSkipped)
        continue;  // r.message says why.
      const mbfuse::PipelineFrame out = pipeline.Process(r.frame);
      if (out.estimate && r.frame.index % 30 == 0) {
        const auto& p = out.estimate->T_M_C.translation();
        std::printf("t=%.2f s  camera at (%.3f, %.3f, %.3f) m  sigma_x %.3f m  %s\n",
                    out.t_ns * 1e-9,
                    p.x(),
                    p.y(),
                    p.z(),
                    std::sqrt(out.estimate->covariance(0, 0)),
                    out.track.valid() ? "model in view" : "odometry only");
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "embed_pipeline: %s\n", e.what());
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
