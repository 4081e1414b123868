// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_tracker_bench: the model-based tracker alone on a sequence: pose error while valid,
// validity, false-valid rate, NEES of the reported covariance, re-acquisition, time per frame.
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mbfuse/common/statistics.h"
#include "mbfuse/evaluation/trajectory_metrics.h"
#include "mbfuse/io/tum_sequence.h"
#include "mbfuse/io/visp_castle_sequence.h"
#include "mbfuse/model/polygon_model.h"
#include "mbfuse/model_tracker/model_tracker.h"

namespace fs = std::filesystem;
using namespace mbfuse;  // A benchmark's main: brevity over qualification.

namespace {

struct Sequence {
  std::string name;
  std::unique_ptr<FrameSource> source;
  std::string model;
  std::optional<Pose3> init_pose;        // When there is no ground truth (ViSP .pos).
  std::vector<Eigen::Vector3d> init_3d;  // For --init points.
  std::vector<Eigen::Vector2d> init_2d;
};

Sequence Open(const std::string& what) {
  const std::string visp = VispImagesRoot();
  Sequence s;
  s.name = what;
  if (what == "cube") {
    s.source = std::make_unique<VispImageSequence>(
        visp + "/mbt/cube/image%04d.pgm", 0, visp + "/mbt/cube.xml");
    s.model = visp + "/mbt/cube.cao";
    s.init_pose = ReadVispPoseFile(visp + "/mbt/cube.0.pos").Inverse();
  } else if (what == "castel") {
    const std::string root = visp + "/mbt-depth/castel";
    s.source = std::make_unique<VispImageSequence>(
        root + "/castel/image_%04d.pgm", 0, root + "/chateau.xml");
    s.model = root + "/chateau.cao";
    s.init_pose = ReadVispPoseFile(root + "/chateau.0.pos").Inverse();
  } else if (what == "castle-simu") {
    const std::string root = visp + "/mbt-depth/Castle-simu";
    s.source = std::make_unique<VispCastleSequence>(root);
    // As ViSP's own test does: the castle plus the ViSP-logo cube beside it, placed by
    // T = [[-1,0,0,-0.2],[0,0,1,0.12],[0,1,0,-0.15]] (cube frame to model frame).
    PolygonModel model = ReadCao(root + "/Models/chateau.cao");
    PolygonModel cube = ReadCao(root + "/Models/cube.cao");
    Eigen::Matrix3d R;
    R << -1, 0, 0, 0, 0, 1, 0, 1, 0;
    for (Eigen::Vector3d& p : cube.points) p = R * p + Eigen::Vector3d(-0.2, 0.12, -0.15);
    AppendModel(cube, &model);
    s.model = (fs::temp_directory_path() / "mbfuse_castle_with_cube.cao").string();
    WriteCao(s.model, model);
  } else {
    s.source = std::make_unique<TumSequence>(what);
    s.model = (fs::path(what) / "model/building.cao").string();
    s.name = fs::path(what).lexically_normal().filename().string();
    if (s.name.empty())
      s.name = fs::path(what).parent_path().filename().string();
    const fs::path init = fs::path(what) / "model/door.init";
    if (fs::exists(init)) {
      s.init_3d = ReadVispInitFile(init.string());
      s.init_2d = ReadImagePoints((fs::path(what) / "model/door.2d.txt").string());
    }
  }
  return s;
}

double RotationDeg(const Pose3& a, const Pose3& b) {
  return a.rotation().angularDistance(b.rotation()) * 180.0 / M_PI;
}

}  // namespace

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  std::string sequence_arg;
  std::string hint = "none";
  std::string init = "auto";
  std::string json_path;
  bool depth = false;
  double hint_sigma_m = 0.005;
  double hint_sigma_deg = 0.3;
  CLI::App app{"Run the ViSP model tracker alone on a sequence and measure it."};
  app.add_option("--sequence",
                 sequence_arg,
                 "A TUM folder with model/ (mbfuse_gen), or cube, castel, castle-simu")
      ->required();
  app.add_option(
         "--hint",
         hint,
         "none (track from the last pose) or truth (ground truth + noise, as a fuser's prediction)")
      ->check(CLI::IsMember({"none", "truth"}));
  app.add_option(
         "--init", init, "auto (ground truth, else the .pos), truth, or points (the .init clicks)")
      ->check(CLI::IsMember({"auto", "truth", "points"}));
  app.add_option("--hint-sigma-m", hint_sigma_m, "Hint noise, metres");
  app.add_option("--hint-sigma-deg", hint_sigma_deg, "Hint noise, degrees");
  app.add_flag("--depth", depth, "Add ViSP's dense depth features");
  ModelTrackerOptions options;
  app.add_option(
      "--me-threshold", options.me_threshold, "Moving-edge contrast threshold (ViSP 3.5 raw)");
  app.add_option("--me-range", options.me_range_px, "Moving-edge search range, px");
  app.add_option(
      "--max-jump-m", options.max_jump_m, "Largest accepted move from the start pose, m");
  app.add_option(
      "--max-jump-deg", options.max_jump_deg, "Largest accepted turn from the start pose, deg");
  app.add_flag("--scanline", options.scanline_visibility, "ViSP's scanline occlusion test");
  app.add_option("--far-clip-m", options.far_clip_m, "Far clipping distance, m");
  app.add_option(
      "--max-sigma-m", options.max_sigma_position_m, "Degenerate above this position sigma, m");
  app.add_option("--inflation",
                 options.information_inflation,
                 "Covariance inflation over the edge information");
  app.add_option("--sigma-floor-m",
                 options.sigma_position_floor_m,
                 "Position sigma added to every covariance, m");
  app.add_option("--sigma-floor-rad",
                 options.sigma_rotation_floor_rad,
                 "Rotation sigma added to every covariance, rad");
  app.add_option("--site-correlation",
                 options.site_correlation,
                 "Correlation of the errors of the sites on one model edge, [0, 1)");
  app.add_option("--margin-deg",
                 options.projection_error_margin_deg,
                 "Projection error margin over the baseline");
  std::string model_override;
  app.add_option("--model",
                 model_override,
                 "Track with this .cao/.wrl instead of the sequence's (e.g. mbfuse_tin2poly's)");
  app.add_option("--json", json_path, "Write the numbers as JSON");
  std::string frames_csv;
  app.add_option("--frames-csv",
                 frames_csv,
                 "Write one line per valid frame: stamp, NEES, errors, sites, site sigma");
  bool verbose = false;
  app.add_flag("--verbose", verbose, "List every false-valid frame");
  CLI11_PARSE(app, argc, argv);
  try {
    Sequence seq = Open(sequence_arg);
    if (!model_override.empty())
      seq.model = model_override;
    const std::vector<StampedPose> truth = seq.source->groundtruth();
    if (hint == "truth" && truth.empty())
      throw std::runtime_error("--hint truth needs ground truth");
    options.use_depth = depth;
    ModelTracker tracker(seq.model, seq.source->camera(), options);
    std::mt19937 rng(1);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::map<int64_t, Pose3> truth_by_stamp;
    for (const StampedPose& p : truth) truth_by_stamp[p.t_ns] = p.T_M_C;
    auto truth_at = [&](int64_t t_ns) -> std::optional<Pose3> {
      const auto it = truth_by_stamp.find(t_ns);
      if (it == truth_by_stamp.end())
        return std::nullopt;
      return it->second;
    };
    std::vector<double> position_errors, rotation_errors, nees, times;
    std::ofstream csv;
    if (!frames_csv.empty()) {
      csv.open(frames_csv);
      if (!csv) {
        throw std::runtime_error(frames_csv + ": cannot write");
      }
      csv << "t_ns,nees,position_error_m,rotation_error_deg,sites,hidden_sites,site_sigma_px,"
             "sigma_position_m,edge_features\n";
    }
    int frames = 0, valid = 0, false_valid = 0, skipped = 0;
    std::map<std::string, int> statuses;
    std::vector<int> reacquire_frames;
    int out_of_view_run = 0;
    int waiting_since = -1;  // Frame at which the model came back into view (ground truth).
    for (FrameResult r = seq.source->Next(); r.status != FrameStatus::kEnd;
         r = seq.source->Next()) {
      if (r.status == FrameStatus::kSkipped) {
        ++skipped;
        continue;
      }
      const RgbdFrame& frame = r.frame;
      const std::optional<Pose3> gt = truth_at(frame.t_ns);
      if (!tracker.initialized()) {
        if ((init == "points") ||
            (init == "auto" && !gt && !seq.init_pose && !seq.init_3d.empty())) {
          tracker.InitFromPoints(frame, seq.init_3d, seq.init_2d);
        } else if (gt && init != "points") {
          tracker.InitFromPose(frame, *gt);
        } else if (seq.init_pose) {
          tracker.InitFromPose(frame, *seq.init_pose);
        } else {
          throw std::runtime_error("no way to initialise: no ground truth, .pos or .init");
        }
      }
      std::optional<Pose3> hint_pose;
      if (hint == "truth" && gt) {
        const Vector6d noise = (Vector6d() << hint_sigma_m * gauss(rng),
                                hint_sigma_m * gauss(rng),
                                hint_sigma_m * gauss(rng),
                                hint_sigma_deg * M_PI / 180 * gauss(rng),
                                hint_sigma_deg * M_PI / 180 * gauss(rng),
                                hint_sigma_deg * M_PI / 180 * gauss(rng))
                                   .finished();
        hint_pose = PosePlus(*gt, noise);
      }
      const TrackResult result = tracker.Track(frame, hint_pose);
      ++frames;
      times.push_back(result.time_ms);
      ++statuses[ToString(result.status)];
      // Whether the model is in view, judged at the true pose (or, without truth, by the tracker).
      bool in_view = true;
      if (gt) {
        double length = 0.0;
        for (const auto& s : tracker.ProjectedModel(*gt)) length += (s[1] - s[0]).norm();
        in_view = length >= options.min_visible_model_px;
      }
      if (!in_view) {
        ++out_of_view_run;
      } else {
        if (out_of_view_run >= 15)
          waiting_since = frames;
        out_of_view_run = 0;
      }
      if (!result.valid())
        continue;
      ++valid;
      if (waiting_since >= 0) {
        reacquire_frames.push_back(frames - waiting_since);
        waiting_since = -1;
      }
      if (gt) {
        const double e_p = (result.pose->T_M_C.translation() - gt->translation()).norm();
        const double e_r = RotationDeg(result.pose->T_M_C, *gt);
        position_errors.push_back(e_p);
        rotation_errors.push_back(e_r);
        const bool wrong = e_p > 0.10 || e_r > 5.0;
        false_valid += wrong;
        if (wrong && verbose) {
          std::printf(
              "  false-valid frame %d: %.3f m %.2f deg, projection error %.1f (baseline %.1f), %d "
              "edges, depth agreement %.2f of %d rays\n",
              frames - 1,
              e_p,
              e_r,
              result.projection_error_deg,
              result.baseline_deg,
              result.edge_features,
              result.depth.score(),
              result.depth.compared);
        }
        nees.push_back(Nees(*gt, result.pose->T_M_C, result.pose->covariance));
        if (csv) {
          csv << result.pose->t_ns << ',' << nees.back() << ',' << e_p << ',' << e_r << ','
              << result.information_sites << ',' << result.hidden_sites << ','
              << result.site_sigma_px << ','
              << std::sqrt(result.pose->covariance.topLeftCorner<3, 3>().trace()) << ','
              << result.edge_features;
          const Vector6d e = PoseMinus(result.pose->T_M_C, *gt);
          for (int i = 0; i < 6; ++i) csv << ',' << e[i];
          for (int i = 0; i < 36; ++i) csv << ',' << result.pose->covariance.data()[i];
          csv << '\n';
        }
      }
    }
    const SampleSummary p = Summarize(position_errors);
    const SampleSummary rot = Summarize(rotation_errors);
    const SampleSummary n = Summarize(nees);
    const SampleSummary t = Summarize(times);
    std::string reacquire;
    for (int f : reacquire_frames) reacquire += (reacquire.empty() ? "" : ",") + std::to_string(f);
    std::printf(
        "%s (%s%s, hint %s): %d frames, valid %.3f, false-valid %d; error median %.4f m %.3f deg, "
        "max %.4f m %.3f deg; NEES mean %.2f median %.2f; re-acquire [%s] frames; time median %.2f "
        "ms "
        "p95 %.2f ms\n",
        seq.name.c_str(),
        depth ? "edges+depth" : "edges",
        "",
        hint.c_str(),
        frames,
        frames ? valid / double(frames) : 0.0,
        false_valid,
        p.median,
        rot.median,
        p.max,
        rot.max,
        n.mean,
        n.median,
        reacquire.c_str(),
        t.median,
        t.p95);
    std::string status_line;
    for (const auto& [name, count] : statuses)
      status_line += " " + name + "=" + std::to_string(count);
    std::printf("  statuses:%s; skipped frames %d\n", status_line.c_str(), skipped);
    if (!json_path.empty()) {
      nlohmann::json j = {
          {"sequence", seq.name},
          {"features", depth ? "edges+depth" : "edges"},
          {"model", seq.model},
          {"hint", hint},
          {"frames", frames},
          {"valid_fraction", frames ? valid / double(frames) : 0.0},
          {"false_valid", false_valid},
          {"position_error_m", {{"median", p.median}, {"p95", p.p95}, {"max", p.max}}},
          {"rotation_error_deg", {{"median", rot.median}, {"p95", rot.p95}, {"max", rot.max}}},
          {"nees", {{"mean", n.mean}, {"median", n.median}}},
          {"reacquire_frames", reacquire_frames},
          {"time_ms", {{"median", t.median}, {"p95", t.p95}, {"max", t.max}}},
          {"statuses", statuses}};
      std::ofstream(json_path) << j.dump(2) << '\n';
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_tracker_bench: %s\n", e.what());
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
