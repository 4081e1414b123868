// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_run: the whole pipeline on one sequence (DESIGN.md, "Executables").
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "mbfuse/evaluation/tum_trajectory.h"
#include "mbfuse/pipeline/run.h"

int main(int argc, char** argv) {
  std::string sequence, out, init = "points";
  mbfuse::RunOptions options;
  bool quiet = false;
  CLI::App app{"Run odometry + ViSP model tracker + fusion on an RGB-D sequence (TUM layout with model/)."};
  app.add_option("--sequence", sequence, "Sequence folder (mbfuse_gen output or a TUM folder with model/)")->required();
  app.add_option("--mode", options.pipeline.mode, "model, odometry, reset, ekf, smoothing, batch")
      ->check(CLI::IsMember({"model", "odometry", "reset", "ekf", "smoothing", "batch"}));
  app.add_option("--out", out, "Output folder: trajectory.txt (TUM), online.txt, report.json")->required();
  app.add_option("--init", init, "points (model/door.init + door.2d.txt, as clicked) or groundtruth")
      ->check(CLI::IsMember({"points", "groundtruth"}));
  app.add_option("--model", options.model_path, "Wireframe (.cao/.wrl); default <sequence>/model/building.cao");
  app.add_option("--frames", options.max_frames, "Process at most this many frames")->check(CLI::NonNegativeNumber);
  app.add_option("--tracker-every", options.pipeline.tracker_every_n_frames, "Model tracker on every n-th frame")
      ->check(CLI::PositiveNumber);
  app.add_option("--window-size", options.pipeline.smoother.window_size, "Smoother window, states");
  app.add_flag("--quiet", quiet, "No progress bar");
  CLI11_PARSE(app, argc, argv);
  // One thread for OpenCV: measured faster here (ORB with 2 threads contends with the rest).
  cv::setNumThreads(1);
  try {
    options.init = mbfuse::ParseInitMode(init);
    std::filesystem::create_directories(out);
    const mbfuse::RunOutput result = mbfuse::RunSequence(sequence, options, [&](int done, int total) {
      if (quiet || (done % 15 != 0 && done != total)) return;
      const int width = 40;
      const int filled = total > 0 ? width * done / total : width;
      std::fprintf(stderr, "\r[%s%s] %d/%d frames", std::string(filled, '#').c_str(),
                   std::string(width - filled, ' ').c_str(), done, total);
      if (done == total) std::fprintf(stderr, "\n");
    });
    mbfuse::WriteTumTrajectory(out + "/trajectory.txt", result.trajectory);
    mbfuse::WriteTumTrajectory(out + "/online.txt", result.online);
    std::ofstream(out + "/report.json") << result.report.dump(2) << '\n';
    const auto& m = result.report["metrics"];
    std::printf("%s %s: %d frames, availability %.3f", result.report["sequence"].get<std::string>().c_str(),
                options.pipeline.mode.c_str(), result.report["frames"].get<int>(), m["availability"].get<double>());
    if (m.contains("ate_rmse_m")) std::printf(", ATE %.4f m, max jump %.4f m", m["ate_rmse_m"].get<double>(), m["max_jump_m"].get<double>());
    std::printf(", frame %.1f ms median; %s/report.json\n", result.report["timing_ms"]["frame"]["median"].get<double>(), out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_run: %s\n", e.what());
    return 1;
  }
  return 0;
}
