// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_run: the whole pipeline on one sequence (docs/executables.md).
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "config_options.h"
#include "mbfuse/common/interrupt_request.h"
#include "mbfuse/common/process_memory.h"
#include "mbfuse/common/tum_trajectory.h"
#include "mbfuse/estimator/fuser.h"
#include "mbfuse/mapping/point_map.h"
#include "mbfuse/model_import/import_building.h"
#include "mbfuse/runner/config.h"
#include "mbfuse/runner/run.h"
#include "mbfuse/runner/run_files.h"
#include "mbfuse/runner/sequence_source.h"
#include "overlays.h"
#include "results_table.h"
#include "viewer.h"

namespace {

/// What the command line asks for besides the run's options.
struct CommandLine {
  std::string sequence, out, video;
  mbfuse::ConfigCommandLine config;
  bool quiet = false, map = false, single_thread = false;
  int overlay_every = 0;
  mbfuse::MapFrameOptions map_frames;
  mbfuse::PointMapOptions map_options;
};

void AddRunOptions(CLI::App* app, CommandLine* cl, mbfuse::RunOptions* options) {
  app->add_option("--sequence",
                  cl->sequence,
                  std::string("The sequence (required): ") + mbfuse::SequenceKinds());
  app->add_option(
      "--out",
      cl->out,
      "Output folder (required): trajectory.txt (TUM), online.txt, report.json, viewer/index.html");
  app->add_option(
      "--model",
      options->model_path,
      "The building model (.cao or .wrl; or .ifc, .gltf/.glb, .obj, .ply, imported); default the "
      "sequence's own (<sequence>/model/building.cao; Castle-simu's castle with the cube "
      "beside it, as ViSP's own test tracks them)");
  app->add_option("--frames", options->max_frames, "Process at most this many frames")
      ->check(CLI::NonNegativeNumber);
  mbfuse::AddConfigOptions(app, &cl->config, /*with_mode=*/true);
}

void AddOutputOptions(CLI::App* app, CommandLine* cl) {
  app->add_option(
         "--overlay-every",
         cl->overlay_every,
         "Write <out>/overlays/NNNNNN.png every n frames: the model drawn at the estimated pose, "
         "coloured by what held it (green: the tracker, cyan: depth against the model, orange: "
         "odometry, magenta: the motion prior)")
      ->check(CLI::NonNegativeNumber);
  app->add_option(
      "--video", cl->video, "Write the same overlays for every frame to this MJPG .avi");
  app->add_flag(
      "--map", cl->map, "Write <out>/cloud.ply: depth at the best estimates, in the model frame");
  app->add_option("--map-every", cl->map_frames.every, "Map every n-th frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app->add_option("--map-keyframe-m",
                  cl->map_frames.keyframe_distance_m,
                  "Map keyframes instead: frames the camera moved this far from the last one, m")
      ->check(CLI::NonNegativeNumber);
  app->add_option(
         "--map-keyframe-deg", cl->map_frames.keyframe_angle_deg, "...or turned this much, degrees")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--map-voxel", cl->map_options.voxel_m, "Map voxel size, m")
      ->check(CLI::PositiveNumber);
  app->add_flag("--single-thread",
                cl->single_thread,
                "One thread: no reader thread, the tracker after the odometry on the same thread "
                "(the same results, slower)");
  app->add_flag("--quiet", cl->quiet, "No progress bar");
}

void ShowProgress(int done, int total) {
  if (done % 15 != 0 && done != total)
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
}

/// A second pass over the frames, at the best (smoothed) estimates rather than the online ones:
/// <out>/cloud.ply.
void WriteMap(const CommandLine& cl,
              const mbfuse::RunOutput& result,
              mbfuse::InterruptRequest& interrupt) {
  std::map<int64_t, mbfuse::Pose3> poses;
  for (const auto& p : result.trajectory) poses[p.t_ns] = p.T_M_C;
  mbfuse::PointMap point_map(cl.map_options);
  mbfuse::MapFrameSelector selector(cl.map_frames);
  mbfuse::OpenedSequence frames = mbfuse::OpenSequence(cl.sequence);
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
  mbfuse::WritePointCloudPly(cl.out + "/cloud.ply", point_map.Cloud());
  std::printf("map: %d frames, %zu points (%zu dropped at the memory bound) in %s/cloud.ply\n",
              point_map.frames(),
              point_map.voxels(),
              point_map.dropped(),
              cl.out.c_str());
}

/// The run in 3D: the building, the estimate over the ground truth, the map, the overlays.
void WriteRunViewer(const CommandLine& cl,
                    const mbfuse::RunOutput& result,
                    const mbfuse::ViewedModel& model,
                    const mbfuse::PinholeCamera& camera,
                    const std::vector<std::pair<int64_t, std::string>>& overlays,
                    mbfuse::FusionMode mode) {
  mbfuse::ViewerData page;
  page.title = result.report["sequence"].get<std::string>() + ": " + mbfuse::ToString(mode);
  page.model_edges = model.model.EdgeSegments();
  page.mesh = mbfuse::ViewerBuildingMesh(cl.sequence, model);
  if (cl.map)
    page.cloud_path = cl.out + "/cloud.ply";
  if (!result.truth.empty())
    page.trajectories.push_back({"ground truth", result.truth, {}});
  page.trajectories.push_back({mbfuse::ToString(mode), result.trajectory, result.tracker_valid_ns});
  page.overlays = overlays;
  page.results_markdown = mbfuse::ResultsTable(nlohmann::json::array({result.report}));
  page.camera = camera;
  mbfuse::WriteViewer(page, cl.out + "/viewer");
}

void PrintSummary(const mbfuse::RunOutput& result, const std::string& out) {
  const auto& m = result.report["metrics"];
  std::printf("%s %s: %d frames, availability %.3f",
              result.report["sequence"].get<std::string>().c_str(),
              result.report["mode"].get<std::string>().c_str(),
              result.report["frames"].get<int>(),
              m["availability"].get<double>());
  if (m.contains("ate_rmse_m"))
    std::printf(", ATE %.4f m, max jump %.4f m",
                m["ate_rmse_m"].get<double>(),
                m["max_jump_m"].get<double>());
  std::printf(", frame %.1f ms median; %s/report.json\n",
              result.report["timing_ms"]["frame"]["median"].get<double>(),
              out.c_str());
}

/// The run and its outputs; the exit status.
int Run(const CommandLine& cl, mbfuse::RunOptions options, mbfuse::InterruptRequest& interrupt) {
  // The wireframe, for the overlays (which need one we read: not a .wrl) and the viewer (which
  // draws one).
  const std::string model_path = mbfuse::SequenceModelPath(cl.sequence, options);
  mbfuse::ViewedModel model;
  // (A missing model or sequence is RunSequence's to report, with the reason.)
  if ((cl.overlay_every > 0 || !cl.video.empty() || mbfuse::IsPolygonModelFile(model_path)) &&
      std::filesystem::is_regular_file(model_path))
    model = mbfuse::ReadViewedModel(model_path);
  mbfuse::RunFiles files(cl.out);
  mbfuse::OverlayWriter overlays(
      cl.out, cl.overlay_every, cl.video, model.model, options.pipeline.mode);
  mbfuse::PinholeCamera camera;
  options.on_frame = [&](const mbfuse::RgbdFrame& frame, const mbfuse::PipelineFrame& f) {
    camera = frame.camera;
    files.Append(f);
    overlays.Add(frame, f);
  };
  options.stop_requested = [&] { return interrupt.Requested(); };
  options.on_problem = [&](const std::string& problem) {
    std::fprintf(stderr, "%smbfuse_run: %s\n", cl.quiet ? "" : "\n", problem.c_str());
  };
  const mbfuse::RunOutput result =
      mbfuse::RunSequence(cl.sequence, options, [&](int done, int total) {
        if (!cl.quiet)
          ShowProgress(done, total);
      });
  if (cl.map)
    WriteMap(cl, result, interrupt);
  WriteRunViewer(cl, result, model, camera, overlays.written(), options.pipeline.mode);
  files.Finish(result);  // Last: a report.json says that every other output is complete.
  PrintSummary(result, cl.out);
  if (interrupt.Requested()) {
    std::fprintf(stderr,
                 "%smbfuse_run: interrupted: the outputs in %s hold the %d frames done\n",
                 cl.quiet ? "" : "\n",
                 cl.out.c_str(),
                 result.report["frames"].get<int>());
    return interrupt.ExitStatus();
  }
  if (result.report.contains("failure")) {
    std::fprintf(stderr,
                 "mbfuse_run: %s: %s\n",
                 cl.sequence.c_str(),
                 result.report["failure"].get<std::string>().c_str());
    return 1;
  }
  return 0;
}

}  // namespace

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  // First, before any thread starts: Ctrl-C then stops the run at the next frame, with its outputs.
  mbfuse::InterruptRequest interrupt;
  CommandLine cl;
  mbfuse::RunOptions options;
  CLI::App app{
      "Run odometry + ViSP model tracker + fusion on an RGB-D sequence and its building model."};
  AddRunOptions(&app, &cl, &options);
  AddOutputOptions(&app, &cl);
  CLI11_PARSE(app, argc, argv);
  // One thread for OpenCV: measured faster here (ORB with 2 threads contends with the rest).
  cv::setNumThreads(1);
  mbfuse::KeepFreedImageMemory();  // Fresh pages for every image cost more than decoding.
  try {
    // The recording's sensor file, then the config file, then whatever the command line set.
    mbfuse::ReadSensorConfig(cl.sequence, &options);
    mbfuse::ApplyCommandLine(app, cl.config, &options);
    if (cl.single_thread) {
      options.read_ahead_frames = 0;
      options.pipeline.concurrent = false;
    }
    if (mbfuse::PrintIfAsked(cl.config, options))
      return 0;
    if (cl.sequence.empty() || cl.out.empty()) {
      std::fprintf(stderr, "mbfuse_run: --sequence and --out are required (--help)\n");
      return 2;
    }
    return Run(cl, options, interrupt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_run: %s\n", e.what());
    return 1;
  }
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
