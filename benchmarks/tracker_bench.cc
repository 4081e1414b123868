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
#include "mbfuse/runner/sequence_source.h"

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
    // As ViSP's own test does, and mbfuse_run's default: the castle with the logo cube beside it.
    s.model = DefaultModelPath(root);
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

/// The command line.
struct BenchArgs {
  std::string sequence, hint = "none", init = "auto", json_path, model_override, frames_csv;
  bool depth = false, verbose = false;
  double hint_sigma_m = 0.005, hint_sigma_deg = 0.3;
  ModelTrackerOptions options;
};

void AddOptions(CLI::App* app, BenchArgs* a) {
  ModelTrackerOptions& options = a->options;
  app->add_option("--sequence",
                  a->sequence,
                  "A TUM folder with model/ (mbfuse_gen), or cube, castel, castle-simu")
      ->required();
  app->add_option(
         "--hint",
         a->hint,
         "none (track from the last pose) or truth (ground truth + noise, as a fuser's prediction)")
      ->check(CLI::IsMember({"none", "truth"}));
  app->add_option("--init",
                  a->init,
                  "auto (ground truth, else the .pos), truth, or points (the .init clicks)")
      ->check(CLI::IsMember({"auto", "truth", "points"}));
  app->add_option("--hint-sigma-m", a->hint_sigma_m, "Hint noise, metres");
  app->add_option("--hint-sigma-deg", a->hint_sigma_deg, "Hint noise, degrees");
  app->add_flag("--depth", a->depth, "Add ViSP's dense depth features");
  app->add_option(
      "--me-threshold", options.me_threshold, "Moving-edge contrast threshold (ViSP 3.5 raw)");
  app->add_option("--me-range", options.me_range_px, "Moving-edge search range, px");
  app->add_option(
      "--max-jump-m", options.max_jump_m, "Largest accepted move from the start pose, m");
  app->add_option(
      "--max-jump-deg", options.max_jump_deg, "Largest accepted turn from the start pose, deg");
  app->add_flag("--scanline", options.scanline_visibility, "ViSP's scanline occlusion test");
  app->add_flag(
      "--keep-hidden-sites",
      [&options](std::int64_t) { options.drop_hidden_sites = false; },
      "Let ViSP search for edges behind walls too (as before drop_hidden_sites)");
  app->add_option("--far-clip-m", options.far_clip_m, "Far clipping distance, m");
  app->add_option(
      "--max-sigma-m", options.max_sigma_position_m, "Degenerate above this position sigma, m");
  app->add_option("--inflation",
                  options.information_inflation,
                  "Covariance inflation over the edge information");
  app->add_option("--sigma-floor-m",
                  options.sigma_position_floor_m,
                  "Position sigma added to every covariance, m");
  app->add_option("--sigma-floor-rad",
                  options.sigma_rotation_floor_rad,
                  "Rotation sigma added to every covariance, rad");
  app->add_option("--site-correlation",
                  options.site_correlation,
                  "Correlation of the errors of the sites on one model edge, [0, 1)");
  app->add_option("--margin-deg",
                  options.projection_error_margin_deg,
                  "Projection error margin over the baseline");
  app->add_option("--model",
                  a->model_override,
                  "Track with this .cao/.wrl instead of the sequence's (e.g. mbfuse_tin2poly's)");
  app->add_option("--json", a->json_path, "Write the numbers as JSON");
  app->add_option("--frames-csv",
                  a->frames_csv,
                  "Write one line per valid frame: stamp, NEES, errors, sites, site sigma");
  app->add_flag("--verbose", a->verbose, "List every false-valid frame");
}

/// What the tracker did, frame by frame, and the numbers it comes to.
class TrackerStats {
 public:
  TrackerStats(const BenchArgs& args) : args_(args) {
    if (args.frames_csv.empty())
      return;
    csv_.open(args.frames_csv);
    if (!csv_)
      throw std::runtime_error(args.frames_csv + ": cannot write");
    // Then the error (PoseMinus, 6 values) and the covariance (36, column-major), unnamed.
    csv_ << "t_ns,nees,position_error_m,rotation_error_deg,sites,hidden_sites,site_sigma_px,"
            "sigma_position_m,edge_features,culled_sites\n";
  }

  void Skipped() { ++skipped_; }

  /// One tracked frame; `in_view`: whether the model is in view at the true pose.
  void Add(const TrackResult& result, const std::optional<Pose3>& gt, bool in_view) {
    ++frames_;
    times_.push_back(result.time_ms);
    ++statuses_[ToString(result.status)];
    if (!in_view) {
      ++out_of_view_run_;
    } else {
      if (out_of_view_run_ >= 15)
        waiting_since_ = frames_;
      out_of_view_run_ = 0;
    }
    if (!result.valid()) {
      if (args_.verbose && result.status == TrackStatus::kLost)
        std::printf("  lost frame %d: %s\n", frames_ - 1, result.reason.c_str());
      return;
    }
    ++valid_;
    if (waiting_since_ >= 0) {
      reacquire_frames_.push_back(frames_ - waiting_since_);
      waiting_since_ = -1;
    }
    if (gt)
      AddError(result, *gt);
  }

  void Print(const std::string& name) const {
    const SampleSummary p = Summarize(position_errors_), rot = Summarize(rotation_errors_);
    const SampleSummary n = Summarize(nees_), t = Summarize(times_);
    std::string reacquire;
    for (int f : reacquire_frames_) reacquire += (reacquire.empty() ? "" : ",") + std::to_string(f);
    std::printf(
        "%s (%s, hint %s): %d frames, valid %.3f, false-valid %d; error median %.4f m %.3f deg, "
        "max %.4f m %.3f deg; NEES mean %.2f median %.2f; re-acquire [%s] frames; time median %.2f "
        "ms p95 %.2f ms\n",
        name.c_str(),
        args_.depth ? "edges+depth" : "edges",
        args_.hint.c_str(),
        frames_,
        frames_ ? valid_ / double(frames_) : 0.0,
        false_valid_,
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
    for (const auto& [status, count] : statuses_)
      status_line += " " + status + "=" + std::to_string(count);
    std::printf("  statuses:%s; skipped frames %d\n", status_line.c_str(), skipped_);
  }

  nlohmann::json Json(const std::string& name, const std::string& model) const {
    const SampleSummary p = Summarize(position_errors_), rot = Summarize(rotation_errors_);
    const SampleSummary n = Summarize(nees_), t = Summarize(times_);
    return {{"sequence", name},
            {"features", args_.depth ? "edges+depth" : "edges"},
            {"model", model},
            {"hint", args_.hint},
            {"frames", frames_},
            {"valid_fraction", frames_ ? valid_ / double(frames_) : 0.0},
            {"false_valid", false_valid_},
            {"position_error_m", {{"median", p.median}, {"p95", p.p95}, {"max", p.max}}},
            {"rotation_error_deg", {{"median", rot.median}, {"p95", rot.p95}, {"max", rot.max}}},
            {"nees", {{"mean", n.mean}, {"median", n.median}}},
            {"reacquire_frames", reacquire_frames_},
            {"time_ms", {{"median", t.median}, {"p95", t.p95}, {"max", t.max}}},
            {"statuses", statuses_}};
  }

 private:
  void AddError(const TrackResult& result, const Pose3& gt) {
    const double e_p = (result.pose->T_M_C.translation() - gt.translation()).norm();
    const double e_r = RotationDeg(result.pose->T_M_C, gt);
    position_errors_.push_back(e_p);
    rotation_errors_.push_back(e_r);
    const bool wrong = IsFalseValid(e_p, e_r);
    false_valid_ += wrong;
    if (wrong && args_.verbose) {
      std::printf(
          "  false-valid frame %d: %.3f m %.2f deg, projection error %.1f (baseline %.1f), %d "
          "edges, depth agreement %.2f of %d rays\n",
          frames_ - 1,
          e_p,
          e_r,
          result.projection_error_deg,
          result.baseline_deg,
          result.edge_features,
          result.depth.score(),
          result.depth.compared);
    }
    nees_.push_back(Nees(gt, result.pose->T_M_C, result.pose->covariance));
    if (!csv_)
      return;
    csv_ << result.pose->t_ns << ',' << nees_.back() << ',' << e_p << ',' << e_r << ','
         << result.information_sites << ',' << result.hidden_sites << ',' << result.site_sigma_px
         << ',' << std::sqrt(result.pose->covariance.topLeftCorner<3, 3>().trace()) << ','
         << result.edge_features << ',' << result.culled_sites;
    const Vector6d e = PoseMinus(result.pose->T_M_C, gt);
    for (int i = 0; i < 6; ++i) csv_ << ',' << e[i];
    for (int i = 0; i < 36; ++i) csv_ << ',' << result.pose->covariance.data()[i];
    csv_ << '\n';
  }

  const BenchArgs& args_;
  std::ofstream csv_;
  std::vector<double> position_errors_, rotation_errors_, nees_, times_;
  int frames_ = 0, valid_ = 0, false_valid_ = 0, skipped_ = 0;
  std::map<std::string, int> statuses_;
  std::vector<int> reacquire_frames_;
  int out_of_view_run_ = 0;
  int waiting_since_ = -1;  // Frame at which the model came back into view (ground truth).
};

void Initialize(const BenchArgs& args,
                const Sequence& seq,
                const RgbdFrame& frame,
                const std::optional<Pose3>& gt,
                ModelTracker* tracker) {
  if ((args.init == "points") ||
      (args.init == "auto" && !gt && !seq.init_pose && !seq.init_3d.empty())) {
    tracker->InitFromPoints(frame, seq.init_3d, seq.init_2d);
  } else if (gt && args.init != "points") {
    tracker->InitFromPose(frame, *gt);
  } else if (seq.init_pose) {
    tracker->InitFromPose(frame, *seq.init_pose);
  } else {
    throw std::runtime_error("no way to initialise: no ground truth, .pos or .init");
  }
}

void RunBench(const BenchArgs& args) {
  Sequence seq = Open(args.sequence);
  if (!args.model_override.empty())
    seq.model = args.model_override;
  const std::vector<StampedPose> truth = seq.source->groundtruth();
  if (args.hint == "truth" && truth.empty())
    throw std::runtime_error("--hint truth needs ground truth");
  ModelTrackerOptions options = args.options;
  options.use_depth = args.depth;
  ModelTracker tracker(seq.model, seq.source->camera(), options);
  std::mt19937 rng(1);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::map<int64_t, Pose3> truth_by_stamp;
  for (const StampedPose& p : truth) truth_by_stamp[p.t_ns] = p.T_M_C;
  TrackerStats stats(args);
  for (FrameResult r = seq.source->Next(); r.status != FrameStatus::kEnd; r = seq.source->Next()) {
    if (r.status == FrameStatus::kSkipped) {
      stats.Skipped();
      continue;
    }
    const RgbdFrame& frame = r.frame;
    const auto found = truth_by_stamp.find(frame.t_ns);
    const std::optional<Pose3> gt =
        found == truth_by_stamp.end() ? std::nullopt : std::optional<Pose3>(found->second);
    if (!tracker.initialized())
      Initialize(args, seq, frame, gt, &tracker);
    std::optional<Pose3> hint_pose;
    if (args.hint == "truth" && gt) {
      const double m = args.hint_sigma_m, rad = args.hint_sigma_deg * M_PI / 180;
      const Vector6d noise = (Vector6d() << m * gauss(rng),
                              m * gauss(rng),
                              m * gauss(rng),
                              rad * gauss(rng),
                              rad * gauss(rng),
                              rad * gauss(rng))
                                 .finished();
      hint_pose = PosePlus(*gt, noise);
    }
    const TrackResult result = tracker.Track(frame, hint_pose);
    // Whether the model is in view, judged at the true pose (or, without truth, by the tracker).
    bool in_view = true;
    if (gt) {
      double length = 0.0;
      for (const auto& s : tracker.ProjectedModel(*gt)) length += (s[1] - s[0]).norm();
      in_view = length >= options.min_visible_model_px;
    }
    stats.Add(result, gt, in_view);
  }
  stats.Print(seq.name);
  if (!args.json_path.empty())
    std::ofstream(args.json_path) << stats.Json(seq.name, seq.model).dump(2) << '\n';
}

}  // namespace

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  BenchArgs args;
  CLI::App app{"Run the ViSP model tracker alone on a sequence and measure it."};
  AddOptions(&app, &args);
  CLI11_PARSE(app, argc, argv);
  try {
    RunBench(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_tracker_bench: %s\n", e.what());
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
