// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_speed_bench: frames per second and latency of the whole pipeline (smoothing, default
// features), with one thread and with two, on the same frames in one run; and whether the results
// are the same bit for bit. Frames come from memory (decoded once, as a live sensor delivers them)
// and from the recording on disk (PNGs decoded during the run).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "mbfuse/common/process_memory.h"
#include "mbfuse/common/statistics.h"
#include "mbfuse/evaluation/association.h"
#include "mbfuse/evaluation/trajectory_metrics.h"
#include "mbfuse/model/polygon_model.h"
#include "mbfuse/runner/report_recorder.h"
#include "mbfuse/runner/run.h"
#include "mbfuse/runner/sequence_source.h"

using namespace mbfuse;  // A benchmark's main: brevity over qualification.
using Clock = std::chrono::steady_clock;

namespace {

double MsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

/// What every run of a sequence shares: how it starts, and with which model.
struct BenchSetup {
  double rate_hz = 30.0;
  InitMode init = InitMode::kPoints;
  std::string model;      // Empty: the sequence's own.
  size_t max_frames = 0;  // 0: all.
};

struct MemoryRun {
  std::vector<PoseEstimate> trajectory;
  // Frame arrival to its pose. Back to back, a frame arrives when the pipeline asks for it, so
  // this is the Process() call's time; live, it includes any wait behind the frame before.
  std::vector<double> latency_ms;
  std::vector<nlohmann::json> stages;  // Each frame's StageTimesMs, with its closures.
  // The frames after which the search stepped (--init auto, relocalisation): their latency, and
  // the step's own time (on the second thread where the next frame had not come).
  std::vector<double> search_frame_latency_ms, search_step_ms;
  double wall_s = 0.0;
  int frames = 0;
};

/// How frames reach the pipeline in a run from memory.
enum class Feed {
  kOneThread,   // Back to back, one thread.
  kTwoThreads,  // Back to back, each Process() told the next frame.
  kLive,        // At the sensor's rate; the next frame is told only if it has already come.
};

/// Starts the pipeline as mbfuse_run does (SetUpInitialization); the ground truth at the first
/// frame for kGroundTruth.
void SetUpStart(const std::string& folder,
                const OpenedSequence& opened,
                const std::string& model,
                InitMode init,
                Pipeline* pipeline) {
  RunOptions options;
  options.init = init;
  const std::vector<StampedPose> truth = opened.source->groundtruth();
  std::string described;
  if (!SetUpInitialization(folder, model, options, *opened.source, truth, pipeline, &described))
    pipeline->SetInitialization(InitMode::kPose, {}, {}, truth.front().T_M_C);
}

MemoryRun RunFromMemory(const std::string& folder,
                        const std::vector<RgbdFrame>& frames,
                        Feed feed,
                        const BenchSetup& setup) {
  const double rate_hz = setup.rate_hz;
  const OpenedSequence opened = OpenSequence(folder);
  PipelineOptions options;
  options.concurrent = feed != Feed::kOneThread;
  RunOptions run_options;
  run_options.model_path = setup.model;
  const std::string model = SequenceModelPath(folder, run_options);
  Pipeline pipeline(model, opened.source->camera(), options);
  SetUpStart(folder, opened, model, setup.init, &pipeline);
  MemoryRun run;
  const Clock::time_point start = Clock::now();
  const auto arrival = [&](size_t i) {
    return feed == Feed::kLive
               ? start + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>(static_cast<double>(i) / rate_hz))
               : Clock::time_point{};
  };
  for (size_t i = 0; i < frames.size(); ++i) {
    Clock::time_point came = arrival(i);
    if (feed == Feed::kLive)
      std::this_thread::sleep_until(came);
    else
      came = Clock::now();  // Back to back: the frame is there as soon as the pipeline asks.
    const bool has_next =
        i + 1 < frames.size() &&
        (feed == Feed::kTwoThreads || (feed == Feed::kLive && Clock::now() >= arrival(i + 1)));
    const PipelineFrame f = pipeline.Process(frames[i], has_next ? &frames[i + 1] : nullptr);
    run.latency_ms.push_back(MsBetween(came, Clock::now()));
    run.stages.push_back(StageTimesMs(f));
    run.stages.back()["closures"] = f.loop_closures_accepted;
    run.frames += f.estimate.has_value();
    if (f.searched) {
      run.search_frame_latency_ms.push_back(run.latency_ms.back());
      run.search_step_ms.push_back(f.localization_ms);
    }
  }
  run.wall_s = MsBetween(start, Clock::now()) * 1e-3;
  run.trajectory = pipeline.Trajectory();
  return run;
}

std::vector<StampedPose> Stamped(const std::vector<PoseEstimate>& estimates) {
  std::vector<StampedPose> out;
  for (const PoseEstimate& e : estimates) out.push_back({e.t_ns, e.T_M_C, e.covariance});
  return out;
}

bool Identical(const std::vector<StampedPose>& a, const std::vector<StampedPose>& b) {
  if (a.size() != b.size())
    return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].t_ns != b[i].t_ns || a[i].T_M_C.translation() != b[i].T_M_C.translation() ||
        a[i].T_M_C.rotation().coeffs() != b[i].T_M_C.rotation().coeffs() ||
        a[i].covariance != b[i].covariance)
      return false;
  }
  return true;
}

double Ate(const std::vector<StampedPose>& trajectory, const std::vector<StampedPose>& truth) {
  const AssociatedPoses pairs = AssociateWithTruth(trajectory, truth, 10'000'000);
  return CompareTrajectories(pairs.estimate, pairs.truth).ate_rmse_m;
}

nlohmann::json Latency(const std::vector<double>& ms) {
  const SampleSummary s = Summarize(ms);
  return {{"median", s.median}, {"p95", s.p95}, {"p99", Percentile(ms, 99)}, {"max", s.max}};
}

double DiskRunSeconds(const std::string& folder,
                      const BenchSetup& setup,
                      bool threads,
                      RunOutput* out) {
  RunOptions options;
  options.init = setup.init;
  options.model_path = setup.model;
  options.max_frames = static_cast<int>(setup.max_frames);
  options.read_ahead_frames = threads ? 2 : 0;
  options.pipeline.concurrent = threads;
  const Clock::time_point start = Clock::now();
  *out = RunSequence(folder, options);
  return MsBetween(start, Clock::now()) * 1e-3;
}

/// The slowest frames of a run, slowest first, with where their time went: the tail's causes.
nlohmann::json SlowestFrames(const MemoryRun& run, size_t count) {
  std::vector<size_t> order(run.latency_ms.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  count = std::min(count, order.size());
  std::partial_sort(order.begin(), order.begin() + count, order.end(), [&](size_t a, size_t b) {
    return run.latency_ms[a] > run.latency_ms[b];
  });
  nlohmann::json slowest = nlohmann::json::array();
  for (size_t k = 0; k < count; ++k)
    slowest.push_back({{"frame", order[k]},
                       {"latency_ms", run.latency_ms[order[k]]},
                       {"stages_ms", run.stages[order[k]]}});
  return slowest;
}

nlohmann::json BenchSequence(const std::string& folder, const BenchSetup& setup) {
  const double rate_hz = setup.rate_hz;
  OpenedSequence opened = OpenSequence(folder);
  const std::vector<StampedPose> truth = opened.source->groundtruth();
  std::vector<RgbdFrame> frames;
  for (FrameResult r = opened.source->Next(); r.status != FrameStatus::kEnd;
       r = opened.source->Next()) {
    if (r.status == FrameStatus::kFrame)
      frames.push_back(std::move(r.frame));
    if (setup.max_frames > 0 && frames.size() == setup.max_frames)
      break;
  }
  if (frames.empty())
    throw std::runtime_error(folder + ": no frames");
  const double n = static_cast<double>(frames.size());
  std::fprintf(
      stderr, "%s: %zu frames in memory; one thread...\n", opened.name.c_str(), frames.size());
  const MemoryRun one = RunFromMemory(folder, frames, Feed::kOneThread, setup);
  std::fprintf(stderr, "  two threads...\n");
  const MemoryRun two = RunFromMemory(folder, frames, Feed::kTwoThreads, setup);
  std::fprintf(stderr, "  live at %.0f Hz...\n", rate_hz);
  const MemoryRun live = RunFromMemory(folder, frames, Feed::kLive, setup);
  std::fprintf(stderr, "  from disk, one thread and two...\n");
  RunOutput disk_one, disk_two;
  const double disk_one_s = DiskRunSeconds(folder, setup, false, &disk_one);
  const double disk_two_s = DiskRunSeconds(folder, setup, true, &disk_two);

  const std::vector<StampedPose> reference = Stamped(one.trajectory);
  const bool identical = Identical(reference, Stamped(two.trajectory)) &&
                         Identical(reference, Stamped(live.trajectory)) &&
                         Identical(reference, disk_one.trajectory) &&
                         Identical(reference, disk_two.trajectory);
  return {
      {"sequence", opened.name},
      {"frames", frames.size()},
      {"memory",
       {{"one_thread_fps", n / one.wall_s},
        {"two_threads_fps", n / two.wall_s},
        {"speedup", one.wall_s / two.wall_s},
        {"one_thread_process_ms", Latency(one.latency_ms)},
        {"two_threads_process_ms", Latency(two.latency_ms)}}},
      {"live",
       {{"rate_hz", rate_hz},
        {"latency_ms", Latency(live.latency_ms)},
        {"poses", live.frames},
        {"slowest", SlowestFrames(live, 10)},
        {"search",
         {{"frames", live.search_step_ms.size()},
          {"frame_latency_ms", Latency(live.search_frame_latency_ms)},
          {"step_ms", Latency(live.search_step_ms)}}}}},
      {"disk",
       {{"one_thread_fps", n / disk_one_s},
        {"two_threads_fps", n / disk_two_s},
        {"speedup", disk_one_s / disk_two_s}}},
      {"bit_identical", identical},
      {"ate_m", Ate(reference, truth)},
      {"ate_two_threads_m", Ate(Stamped(two.trajectory), truth)},
  };
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Frames per second and latency of the pipeline with one thread and with two (same run, same "
      "frames), and whether their results are bit-identical."};
  std::vector<std::string> sequences;
  std::string json_path;
  BenchSetup setup;
  app.add_option("--sequences", sequences, "TUM folders (mbfuse_gen's output)")->required();
  app.add_option("--json", json_path, "Write the results here");
  app.add_option("--rate", setup.rate_hz, "Sensor rate of the live run, Hz")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  std::string init = "points";
  app.add_option("--init",
                 init,
                 "points (<model>.init + <model>.2d.txt, or door.init + door.2d.txt), pose "
                 "(<model>.0.pos), auto (the search; its steps are timed apart), or groundtruth")
      ->check(CLI::IsMember({"points", "pose", "auto", "groundtruth"}))
      ->capture_default_str();
  app.add_option("--model", setup.model, "Another model than the sequence's (e.g. a bigger one)")
      ->check(CLI::ExistingFile);
  app.add_option("--frames", setup.max_frames, "At most this many frames (0: all)");
  bool default_malloc = false;
  app.add_flag("--default-malloc",
               default_malloc,
               "Leave glibc's malloc thresholds as they are (to measure what KeepFreedImageMemory "
               "gains)");
  CLI11_PARSE(app, argc, argv);
  setup.init = ParseInitMode(init);
  cv::setNumThreads(1);  // As mbfuse_run: OpenCV's own pool contends with the pipeline's threads.
  if (!default_malloc)
    mbfuse::KeepFreedImageMemory();  // Fresh pages for every image cost more than decoding.
  nlohmann::json results = nlohmann::json::array();
  try {
    for (const std::string& folder : sequences) {
      results.push_back(BenchSequence(folder, setup));
      const nlohmann::json& r = results.back();
      std::printf(
          "%-14s memory %5.1f -> %5.1f fps (x%.2f), Process() median %4.1f -> %4.1f ms; live %.0f "
          "Hz latency median %4.1f p95 %4.1f p99 %4.1f max %4.1f ms; disk %5.1f -> %5.1f fps; "
          "bit-identical %s; ATE "
          "%.4f m\n",
          r["sequence"].get<std::string>().c_str(),
          r["memory"]["one_thread_fps"].get<double>(),
          r["memory"]["two_threads_fps"].get<double>(),
          r["memory"]["speedup"].get<double>(),
          r["memory"]["one_thread_process_ms"]["median"].get<double>(),
          r["memory"]["two_threads_process_ms"]["median"].get<double>(),
          setup.rate_hz,
          r["live"]["latency_ms"]["median"].get<double>(),
          r["live"]["latency_ms"]["p95"].get<double>(),
          r["live"]["latency_ms"]["p99"].get<double>(),
          r["live"]["latency_ms"]["max"].get<double>(),
          r["disk"]["one_thread_fps"].get<double>(),
          r["disk"]["two_threads_fps"].get<double>(),
          r["bit_identical"].get<bool>() ? "yes" : "NO",
          r["ate_m"].get<double>());
      const nlohmann::json& search = r["live"]["search"];
      if (search["frames"].get<size_t>() > 0)
        std::printf(
            "%-14s live search: %zu steps, each p95 %4.1f max %4.1f ms; the frames after "
            "them: latency p95 %4.1f max %4.1f ms\n",
            "",
            search["frames"].get<size_t>(),
            search["step_ms"]["p95"].get<double>(),
            search["step_ms"]["max"].get<double>(),
            search["frame_latency_ms"]["p95"].get<double>(),
            search["frame_latency_ms"]["max"].get<double>());
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_speed_bench: %s\n", e.what());
    return 1;
  }
  if (!json_path.empty())
    std::ofstream(json_path) << results.dump(2) << "\n";
  bool all_identical = true;
  for (const auto& r : results) all_identical = all_identical && r["bit_identical"].get<bool>();
  return all_identical ? 0 : 2;  // A difference is a defect, not a number.
}
