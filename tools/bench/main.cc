// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_bench: sequences x modes through the whole pipeline; results.json (a list of report.json
// objects), results.md (one table), and per-run trajectories.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "config_options.h"
#include "mbfuse/common/atomic_file.h"
#include "mbfuse/common/interrupt_request.h"
#include "mbfuse/common/process_memory.h"
#include "mbfuse/model/polygon_model.h"
#include "mbfuse/model_import/import_building.h"
#include "mbfuse/runner/config.h"
#include "mbfuse/runner/run.h"
#include "mbfuse/runner/run_files.h"
#include "mbfuse/runner/sequence_source.h"
#include "plots.h"
#include "results_table.h"
#include "viewer.h"

namespace {

std::vector<std::string> Split(const std::string& list) {
  std::vector<std::string> items;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty())
      items.push_back(item);
  }
  return items;
}

/// Every mode's run of one sequence.
struct SequenceRuns {
  std::vector<mbfuse::PlotSeries> best, online;
  std::vector<mbfuse::ViewerTrajectory> viewed;
  nlohmann::json summaries = nlohmann::json::array();  ///< Each report without its rows.
  std::vector<std::string> failures;
};

SequenceRuns RunModes(const std::string& sequence,
                      const std::string& folder,
                      const std::vector<mbfuse::FusionMode>& modes,
                      mbfuse::RunOptions options,
                      mbfuse::InterruptRequest& interrupt) {
  SequenceRuns runs;
  for (const mbfuse::FusionMode parsed_mode : modes) {
    if (interrupt.Requested())
      break;
    options.pipeline.mode = parsed_mode;
    const std::string mode = mbfuse::ToString(parsed_mode);
    std::fprintf(stderr, "mbfuse_bench: %s / %s\n", sequence.c_str(), mode.c_str());
    mbfuse::RunFiles files(folder + "/" + mode);
    options.on_frame = [&](const mbfuse::RgbdFrame&, const mbfuse::PipelineFrame& f) {
      files.Append(f);
    };
    const mbfuse::RunOutput run = mbfuse::RunSequence(sequence, options, [&](int done, int total) {
      if (done % 60 == 0 || done == total)
        std::fprintf(stderr, "\r  %d/%d frames", done, total);
      if (done == total)
        std::fprintf(stderr, "\n");
    });
    files.Finish(run);
    // The per-frame rows stay in the run's own report.json; the summary keeps the totals.
    nlohmann::json summary = run.report;
    summary.erase("per_frame");
    if (run.report.contains("failure"))
      runs.failures.push_back(sequence + " / " + mode + ": " +
                              run.report["failure"].get<std::string>());
    runs.summaries.push_back(summary);
    runs.viewed.push_back({mode, run.trajectory, run.tracker_valid_ns});
    runs.best.push_back({mode, run.trajectory});
    runs.online.push_back({mode, run.online});
  }
  return runs;
}

/// Who wins, at a glance: trajectories from above, error over time, when each mode had a pose,
/// and the same in 3D (every mode over the ground truth in the building). Returns the files.
std::vector<std::string> WritePlots(const std::string& sequence,
                                    const std::string& model_path,
                                    const std::string& dir,
                                    SequenceRuns runs) {
  const mbfuse::OpenedSequence frames = mbfuse::OpenSequence(sequence);
  const std::string name = frames.name;
  const std::vector<mbfuse::StampedPose> truth = frames.source->groundtruth();
  // The model the runs used, once, for the floor plan and the viewer (any format we read; ViSP's
  // .wrl is not drawn), with its storeys when it is a building.
  const mbfuse::ViewedModel model = mbfuse::IsPolygonModelFile(model_path)
                                        ? mbfuse::ReadViewedModel(model_path)
                                        : mbfuse::ViewedModel{};
  mbfuse::WriteTopDownSvg(dir + "/trajectories.svg",
                          name + ": trajectories from above",
                          truth,
                          runs.best,
                          mbfuse::FloorPlan(model.model, model.storeys, truth));
  mbfuse::WriteErrorSvg(
      dir + "/error.svg", name + ": position error of the best estimate", truth, runs.best);
  if (!truth.empty()) {
    mbfuse::WriteAvailabilitySvg(dir + "/availability.svg",
                                 name + ": frames with a pose (online)",
                                 truth.front().t_ns,
                                 truth.back().t_ns,
                                 runs.online);
  }
  std::vector<std::string> plots;
  for (const char* plot : {"trajectories.svg", "error.svg", "availability.svg"})
    plots.push_back(dir + "/" + plot);
  mbfuse::ViewerData page;
  page.title = name + " (mbfuse_bench)";
  page.model_edges = model.model.EdgeSegments();
  page.mesh = mbfuse::ViewerBuildingMesh(sequence, model);
  runs.viewed.insert(runs.viewed.begin(), mbfuse::ViewerTrajectory{"ground truth", truth, {}});
  page.trajectories = std::move(runs.viewed);
  page.results_markdown = mbfuse::ResultsTable(runs.summaries);
  page.camera = frames.source->camera();
  mbfuse::WriteViewer(page, dir + "/viewer");
  plots.push_back(dir + "/viewer/index.html");
  return plots;
}

/// results.json and results.md, the table on stdout; the exit status.
int WriteResults(const std::string& out,
                 const nlohmann::json& results,
                 const std::vector<std::string>& plots,
                 const std::vector<std::string>& failures,
                 mbfuse::InterruptRequest& interrupt) {
  std::filesystem::create_directories(out);
  mbfuse::WriteFileAtomically(out + "/results.json", results.dump(2) + "\n");
  const std::string table = mbfuse::ResultsTable(results);
  mbfuse::WriteFileAtomically(out + "/results.md", table);
  std::printf("%s", table.c_str());
  std::printf("results: %s/results.md, %s/results.json\nplots:", out.c_str(), out.c_str());
  for (const std::string& plot : plots) std::printf(" %s", plot.c_str());
  std::printf("\n");
  // The other runs are still tabulated, but the job as asked was not done.
  for (const std::string& failure : failures)
    std::fprintf(stderr, "mbfuse_bench: %s\n", failure.c_str());
  if (interrupt.Requested()) {
    std::fprintf(stderr, "mbfuse_bench: interrupted: %s holds the runs done\n", out.c_str());
    return interrupt.ExitStatus();
  }
  return failures.empty() ? 0 : 1;
}

}  // namespace

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  // First, before any thread starts: Ctrl-C then stops at the next frame and tabulates the runs
  // done, the one it stopped included.
  mbfuse::InterruptRequest interrupt;
  std::vector<std::string> sequences;
  std::string modes = mbfuse::FusionModeNames(","), out;
  mbfuse::RunOptions options;
  mbfuse::ConfigCommandLine config;
  CLI::App app{"Run every mode on every sequence and tabulate who wins."};
  app.add_option("--sequences",
                 sequences,
                 std::string("Sequences (required), each ") + mbfuse::SequenceKinds());
  app.add_option("--modes", modes, "Comma-separated modes, of " + mbfuse::FusionModeNames())
      ->capture_default_str();
  app.add_option(
      "--out", out, "Output folder (required): results.json, results.md, <sequence>/<mode>/");
  app.add_option("--model",
                 options.model_path,
                 "The building model for every sequence (.cao or .wrl; or .ifc, .gltf/.glb, .obj, "
                 ".ply, imported); default each sequence's own");
  app.add_option("--frames", options.max_frames, "At most this many frames per sequence");
  mbfuse::AddConfigOptions(&app, &config, /*with_mode=*/false);
  CLI11_PARSE(app, argc, argv);
  std::vector<mbfuse::FusionMode> parsed_modes;
  for (const std::string& name : Split(modes)) {
    const std::optional<mbfuse::FusionMode> mode = mbfuse::ParseFusionMode(name);
    if (!mode) {
      std::fprintf(stderr,
                   "mbfuse_bench: unknown mode '%s' (%s)\n",
                   name.c_str(),
                   mbfuse::FusionModeNames().c_str());
      return 2;
    }
    parsed_modes.push_back(*mode);
  }
  // One thread for OpenCV: measured faster here (ORB with 2 threads contends with the rest).
  cv::setNumThreads(1);
  mbfuse::KeepFreedImageMemory();  // Fresh pages for every image cost more than decoding.
  try {
    // Each sequence's own sensor file first (below), then the file, then whatever the command
    // line set explicitly.
    const mbfuse::RunOptions defaults = options;
    mbfuse::ApplyCommandLine(app, config, &options);
    if (mbfuse::PrintIfAsked(config, options))
      return 0;
    if (sequences.empty() || out.empty()) {
      std::fprintf(stderr, "mbfuse_bench: --sequences and --out are required (--help)\n");
      return 2;
    }
    nlohmann::json results = nlohmann::json::array();
    std::vector<std::string> plots, failures;
    options.on_problem = [](const std::string& problem) {
      std::fprintf(stderr, "\nmbfuse_bench: %s\n", problem.c_str());
    };
    options.stop_requested = [&] { return interrupt.Requested(); };
    for (const std::string& sequence : sequences) {
      if (interrupt.Requested())
        break;
      const std::string dir = out + "/" + mbfuse::SequenceName(sequence);
      mbfuse::RunOptions for_sequence = defaults;
      mbfuse::ReadSensorConfig(sequence, &for_sequence);
      mbfuse::ApplyCommandLine(app, config, &for_sequence);
      for_sequence.on_problem = options.on_problem;
      for_sequence.stop_requested = options.stop_requested;
      SequenceRuns runs = RunModes(sequence, dir, parsed_modes, for_sequence, interrupt);
      for (const auto& summary : runs.summaries) results.push_back(summary);
      failures.insert(failures.end(), runs.failures.begin(), runs.failures.end());
      const std::vector<std::string> written = WritePlots(
          sequence, mbfuse::SequenceModelPath(sequence, for_sequence), dir, std::move(runs));
      plots.insert(plots.end(), written.begin(), written.end());
    }
    return WriteResults(out, results, plots, failures, interrupt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_bench: %s\n", e.what());
    return 1;
  }
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
