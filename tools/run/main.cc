// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_run: the whole pipeline on one sequence (docs/executables.md).
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "mbfuse/common/process_memory.h"
#include "mbfuse/common/tum_trajectory.h"
#include "mbfuse/estimator/fuser.h"
#include "mbfuse/mapping/point_map.h"
#include "mbfuse/model/model_projection.h"
#include "mbfuse/pipeline/config.h"
#include "mbfuse/pipeline/run.h"
#include "mbfuse/pipeline/sequence_source.h"
#include "results_table.h"
#include "viewer.h"

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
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
    std::filesystem::create_directories(out);
    cv::VideoWriter writer;
    // The wireframe, for the overlays (which need a .cao) and the viewer (which draws one).
    const std::string model_path = mbfuse::SequenceModelPath(sequence, options);
    mbfuse::PolygonModel model;
    // (A missing model or sequence is RunSequence's to report, with the reason.)
    if ((overlay_every > 0 || !video.empty() || mbfuse::IsCaoFile(model_path)) &&
        std::filesystem::is_regular_file(model_path))
      model = mbfuse::ReadCao(model_path);
    if (overlay_every > 0)
      std::filesystem::create_directories(out + "/overlays");
    int index = 0;
    std::vector<std::pair<int64_t, std::string>> overlays;  // For the viewer, relative to it.
    mbfuse::PinholeCamera camera;
    options.on_frame = [&](const mbfuse::RgbdFrame& frame, const mbfuse::PipelineFrame& f) {
      const bool write_png = overlay_every > 0 && index % overlay_every == 0;
      ++index;
      camera = frame.camera;
      if (!write_png && video.empty())
        return;
      cv::Mat image = frame.bgr.clone();
      if (f.estimate) {
        // The colour says which measurement held the pose (BGR).
        const std::string held = f.HeldBy();
        const cv::Scalar color = held == "tracker"    ? cv::Scalar(0, 220, 0)
                                 : held == "depth"    ? cv::Scalar(255, 200, 0)
                                 : held == "odometry" ? cv::Scalar(0, 140, 255)
                                                      : cv::Scalar(200, 0, 255);
        for (const auto& e : mbfuse::VisibleEdges(model, frame.camera, 0.1, f.estimate->T_M_C)) {
          cv::line(image,
                   cv::Point2d(e.a_px.x(), e.a_px.y()),
                   cv::Point2d(e.b_px.x(), e.b_px.y()),
                   color,
                   2,
                   cv::LINE_AA);
        }
      }
      const std::string label =
          std::string(mbfuse::ToString(options.pipeline.mode)) +
          (f.estimate ? std::string("  held by ") + f.HeldBy() : "  (no pose)") +
          (f.tracked ? std::string("  tracker: ") + mbfuse::ToString(f.track.status) : "") +
          (f.alignment ? "  depth rank " + std::to_string(f.alignment->rank) : "");
      cv::putText(image,
                  label,
                  cv::Point(10, 25),
                  cv::FONT_HERSHEY_SIMPLEX,
                  0.45,
                  cv::Scalar(255, 255, 255),
                  2);
      // Where the run stands: tracking, searching, ambiguous (n hypotheses), relocalised.
      std::string where = mbfuse::ToString(f.localization);
      if (f.localization == mbfuse::LocalizationStatus::kAmbiguous)
        where += " (" + std::to_string(f.hypotheses) + " hypotheses)";
      if (f.kidnapped)
        where += " after a kidnap: the window restarted";
      cv::putText(image,
                  where,
                  cv::Point(10, 48),
                  cv::FONT_HERSHEY_SIMPLEX,
                  0.5,
                  f.localization == mbfuse::LocalizationStatus::kTracking ? cv::Scalar(0, 220, 0)
                                                                          : cv::Scalar(0, 200, 255),
                  2);
      if (write_png) {
        char name[64];
        std::snprintf(name, sizeof(name), "/overlays/%06d.png", index - 1);
        cv::imwrite(out + name, image);
        overlays.emplace_back(frame.t_ns, std::string("..") + name);
      }
      if (!video.empty()) {
        if (!writer.isOpened() &&
            !writer.open(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0, image.size())) {
          throw std::runtime_error(video + ": cannot write the video");
        }
        writer.write(image);
      }
    };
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
    mbfuse::WriteTumTrajectory(out + "/trajectory.txt", result.trajectory);
    if (map) {
      // A second pass over the frames, at the best (smoothed) estimates rather than the online
      // ones.
      std::map<int64_t, mbfuse::Pose3> poses;
      for (const auto& p : result.trajectory) poses[p.t_ns] = p.T_M_C;
      mbfuse::PointMap point_map(map_options);
      mbfuse::MapFrameSelector selector(map_frames);
      mbfuse::OpenedSequence frames = mbfuse::OpenSequence(sequence);
      for (mbfuse::FrameResult r = frames.source->Next(); r.status != mbfuse::FrameStatus::kEnd;
           r = frames.source->Next()) {
        if (r.status != mbfuse::FrameStatus::kFrame)
          continue;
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
    mbfuse::WriteTumTrajectory(out + "/online.txt", result.online);
    std::ofstream(out + "/report.json") << result.report.dump(2) << '\n';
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
    page.overlays = overlays;
    page.results_markdown = mbfuse::ResultsTable(nlohmann::json::array({result.report}));
    page.camera = camera;
    mbfuse::WriteViewer(page, out + "/viewer");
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
