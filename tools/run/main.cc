// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_run: the whole pipeline on one sequence (docs/executables.md).
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "mbfuse/common/interrupt_request.h"
#include "mbfuse/common/process_memory.h"
#include "mbfuse/common/tum_trajectory.h"
#include "mbfuse/estimator/fuser.h"
#include "mbfuse/mapping/point_map.h"
#include "mbfuse/runner/config.h"
#include "mbfuse/runner/run.h"
#include "mbfuse/runner/sequence_source.h"
#include "overlays.h"
#include "results_table.h"
#include "mbfuse/runner/run_files.h"
#include "viewer.h"

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  // First, before any thread starts: Ctrl-C then stops the run at the next frame, with its outputs.
  mbfuse::InterruptRequest interrupt;
  std::string sequence, out, init = "points";
  mbfuse::RunOptions options;
  std::string config;
  bool quiet = false;
  CLI::App app{
      "Run odometry + ViSP model tracker + fusion on an RGB-D sequence and its building model."};
  app.add_option("--sequence", sequence, std::string("The sequence: ") + mbfuse::SequenceKinds())
      ->required();
  std::map<std::string, mbfuse::FusionMode> modes_by_name;
  for (const mbfuse::FusionMode mode : mbfuse::AllFusionModes())
    modes_by_name[mbfuse::ToString(mode)] = mode;
  app.add_option("--mode",
                 options.pipeline.mode,
                 mbfuse::FusionModeNames() +
                     " (model: the tracker alone; reset: the paper, ungated; reset_gated: behind "
                     "the chi-squared gate)")
      ->transform(CLI::CheckedTransformer(modes_by_name));
  app.add_option("--out",
                 out,
                 "Output folder: trajectory.txt (TUM), online.txt, report.json, viewer/index.html")
      ->required();
  app.add_option("--init",
                 init,
                 "points (model/door.init + door.2d.txt, as clicked), groundtruth, or auto (found "
                 "from the frames; relocalises after a loss)")
      ->check(CLI::IsMember({"points", "groundtruth", "auto"}));
  app.add_option(
      "--model",
      options.model_path,
      "Wireframe (.cao/.wrl); default the sequence's own (<sequence>/model/building.cao, "
      "Castle-simu's Models/chateau.cao)");
  app.add_option("--frames", options.max_frames, "Process at most this many frames")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--tracker-every",
                 options.pipeline.tracker_every_n_frames,
                 "Model tracker on every n-th frame")
      ->check(CLI::PositiveNumber);
  app.add_option("--window-size", options.pipeline.smoother.window_size, "Smoother window, states");
  app.add_option(
      "--config", config, "Pipeline config (YAML; config/pipeline.yaml documents every key)");
  int overlay_every = 0;
  std::string video;
  app.add_option(
         "--overlay-every",
         overlay_every,
         "Write <out>/overlays/NNNNNN.png every n frames: the model drawn at the estimated pose, "
         "coloured by what held it (green: the tracker, cyan: depth against the model, orange: "
         "odometry, magenta: the motion prior)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--video", video, "Write the same overlays for every frame to this MJPG .avi");
  bool map = false;
  mbfuse::MapFrameOptions map_frames;
  mbfuse::PointMapOptions map_options;
  app.add_flag(
      "--map", map, "Write <out>/cloud.ply: depth at the best estimates, in the model frame");
  app.add_option("--map-every", map_frames.every, "Map every n-th frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--map-keyframe-m",
                 map_frames.keyframe_distance_m,
                 "Map keyframes instead: frames the camera moved this far from the last one, m")
      ->check(CLI::NonNegativeNumber);
  app.add_option(
         "--map-keyframe-deg", map_frames.keyframe_angle_deg, "...or turned this much, degrees")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--map-voxel", map_options.voxel_m, "Map voxel size, m")
      ->check(CLI::PositiveNumber);
  bool single_thread = false;
  app.add_flag("--single-thread",
               single_thread,
               "One thread: no reader thread, the tracker after the odometry on the same thread "
               "(the same results, slower)");
  app.add_flag("--quiet", quiet, "No progress bar");
  CLI11_PARSE(app, argc, argv);
  // One thread for OpenCV: measured faster here (ORB with 2 threads contends with the rest).
  cv::setNumThreads(1);
  mbfuse::KeepFreedImageMemory();  // Fresh pages for every image cost more than decoding.
  try {
    // The file first, then whatever the command line set explicitly.
    mbfuse::MergePipelineConfig(
        config,
        {app.count("--mode") > 0, app.count("--tracker-every") > 0, app.count("--window-size") > 0},
        &options);
    if (config.empty() || app.count("--init"))
      options.init = mbfuse::ParseInitMode(init);
    if (single_thread) {
      options.read_ahead_frames = 0;
      options.pipeline.concurrent = false;
    }
    // The wireframe, for the overlays (which need a .cao) and the viewer (which draws one).
    const std::string model_path = mbfuse::SequenceModelPath(sequence, options);
    mbfuse::PolygonModel model;
    // (A missing model or sequence is RunSequence's to report, with the reason.)
    if ((overlay_every > 0 || !video.empty() || mbfuse::IsCaoFile(model_path)) &&
        std::filesystem::is_regular_file(model_path))
      model = mbfuse::ReadCao(model_path);
    mbfuse::RunFiles files(out);
    mbfuse::OverlayWriter overlays(out, overlay_every, video, model, options.pipeline.mode);
    mbfuse::PinholeCamera camera;
    options.on_frame = [&](const mbfuse::RgbdFrame& frame, const mbfuse::PipelineFrame& f) {
      camera = frame.camera;
      files.Append(f);
      overlays.Add(frame, f);
    };
    options.stop_requested = [&] { return interrupt.Requested(); };
    options.on_problem = [&](const std::string& problem) {
      std::fprintf(stderr, "%smbfuse_run: %s\n", quiet ? "" : "\n", problem.c_str());
    };
    const mbfuse::RunOutput result =
        mbfuse::RunSequence(sequence, options, [&](int done, int total) {
          if (quiet || (done % 15 != 0 && done != total))
            return;
          const int width = 40;
          const int filled = total > 0 ? width * done / total : width;
          std::fprintf(stderr,
                       "\r[%s%s] %d/%d frames",
                       std::string(filled, '#').c_str(),
                       std::string(width - filled, ' ').c_str(),
                       done,
                       total);
          if (done == total)
            std::fprintf(stderr, "\n");
        });
    if (map) {
      // A second pass over the frames, at the best (smoothed) estimates rather than the online
      // ones.
      std::map<int64_t, mbfuse::Pose3> poses;
      for (const auto& p : result.trajectory) poses[p.t_ns] = p.T_M_C;
      mbfuse::PointMap point_map(map_options);
      mbfuse::MapFrameSelector selector(map_frames);
      mbfuse::OpenedSequence frames = mbfuse::OpenSequence(sequence);
      const int64_t last_ns = result.trajectory.empty() ? -1 : result.trajectory.back().t_ns;
      for (mbfuse::FrameResult r = frames.source->Next(); r.status != mbfuse::FrameStatus::kEnd;
           r = frames.source->Next()) {
        if (r.status != mbfuse::FrameStatus::kFrame)
          continue;
        if (r.frame.t_ns > last_ns || interrupt.Requested())
          break;  // Past the frames the run did (--frames, Ctrl-C), or Ctrl-C now.
        const auto it = poses.find(r.frame.t_ns);
        if (it != poses.end() && selector.Select(r.frame.index, it->second))
          point_map.Integrate(r.frame, it->second);
      }
      mbfuse::WritePointCloudPly(out + "/cloud.ply", point_map.Cloud());
      std::printf("map: %d frames, %zu points (%zu dropped at the memory bound) in %s/cloud.ply\n",
                  point_map.frames(),
                  point_map.voxels(),
                  point_map.dropped(),
                  out.c_str());
    }
    // The run in 3D: the building, the estimate over the ground truth, the map, the overlays.
    mbfuse::ViewerData page;
    page.title = result.report["sequence"].get<std::string>() + ": " +
                 mbfuse::ToString(options.pipeline.mode);
    page.model_edges = model.EdgeSegments();
    page.mesh_path = sequence + "/model/building.ply";
    if (map)
      page.cloud_path = out + "/cloud.ply";
    const std::vector<mbfuse::StampedPose>& truth = result.truth;
    if (!truth.empty())
      page.trajectories.push_back({"ground truth", truth, {}});
    page.trajectories.push_back(
        {mbfuse::ToString(options.pipeline.mode), result.trajectory, result.tracker_valid_ns});
    page.overlays = overlays.written();
    page.results_markdown = mbfuse::ResultsTable(nlohmann::json::array({result.report}));
    page.camera = camera;
    mbfuse::WriteViewer(page, out + "/viewer");
    files.Finish(result);  // Last: a report.json says that every other output is complete.
    const auto& m = result.report["metrics"];
    std::printf("%s %s: %d frames, availability %.3f",
                result.report["sequence"].get<std::string>().c_str(),
                mbfuse::ToString(options.pipeline.mode),
                result.report["frames"].get<int>(),
                m["availability"].get<double>());
    if (m.contains("ate_rmse_m"))
      std::printf(", ATE %.4f m, max jump %.4f m",
                  m["ate_rmse_m"].get<double>(),
                  m["max_jump_m"].get<double>());
    std::printf(", frame %.1f ms median; %s/report.json\n",
                result.report["timing_ms"]["frame"]["median"].get<double>(),
                out.c_str());
    if (interrupt.Requested()) {
      std::fprintf(stderr,
                   "%smbfuse_run: interrupted: the outputs in %s hold the %d frames done\n",
                   quiet ? "" : "\n",
                   out.c_str(),
                   result.report["frames"].get<int>());
      return interrupt.ExitStatus();
    }
    if (result.report.contains("failure")) {
      std::fprintf(stderr,
                   "mbfuse_run: %s: %s\n",
                   sequence.c_str(),
                   result.report["failure"].get<std::string>().c_str());
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_run: %s\n", e.what());
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
