// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_render_bench: per-frame time of the synthetic RGB-D renderer on one core, per scenario
// (rendering only: ray casting, texture, shading, image and depth noise; no PNG writing).
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "mbfuse/common/statistics.h"
#include "mbfuse/common/stopwatch.h"
#include "mbfuse/sim/renderer.h"
#include "mbfuse/sim/scenario.h"

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  int frames = 60;
  int blur = 1;
  std::string json_path;
  CLI::App app{"Time the synthetic renderer (one thread) on frames spread over each scenario."};
  app.add_option("--frames", frames, "Frames per scenario, evenly spread")
      ->check(CLI::PositiveNumber);
  app.add_option("--motion-blur", blur, "Renders per frame for motion blur")
      ->check(CLI::Range(1, 32));
  app.add_option("--json", json_path, "Write the numbers as JSON");
  CLI11_PARSE(app, argc, argv);
  cv::setNumThreads(1);

  const mbfuse::Building building = mbfuse::MakeBuilding();
  mbfuse::RenderOptions options;
  options.motion_blur_samples = blur;
  const mbfuse::Renderer renderer(building, mbfuse::KinectCamera(), options);
  nlohmann::json results = nlohmann::json::object();
  std::printf("%-12s %7s %9s %9s %9s\n", "scenario", "frames", "median", "p95", "max");
  for (const std::string& name : mbfuse::ScenarioNames()) {
    const mbfuse::Scenario scenario = mbfuse::MakeScenario(name, building);
    std::vector<double> ms;
    for (int i = 0; i < frames; ++i) {
      const double t = scenario.duration_s() * i / frames;
      const mbfuse::Pose3 pose = mbfuse::ScenarioPose(scenario, t, 1);
      std::vector<mbfuse::Pose3> exposure;
      for (int k = 0; blur > 1 && k < blur; ++k) {
        exposure.push_back(mbfuse::ScenarioPose(scenario, t + 0.015 * (k / (blur - 1.0) - 0.5), 1));
      }
      const mbfuse::Stopwatch timer;
      const mbfuse::RenderedFrame frame =
          renderer.Render(pose, static_cast<uint64_t>(i), false, exposure);
      ms.push_back(timer.ElapsedMs());
      if (frame.bgr.empty())
        return 1;
    }
    const mbfuse::SampleSummary s = mbfuse::Summarize(ms);
    std::printf(
        "%-12s %7d %7.1f ms %7.1f ms %7.1f ms\n", name.c_str(), frames, s.median, s.p95, s.max);
    results[name] = {
        {"frames", frames}, {"median_ms", s.median}, {"p95_ms", s.p95}, {"max_ms", s.max}};
  }
  if (!json_path.empty()) {
    std::ofstream(json_path)
        << nlohmann::json{{"motion_blur_samples", blur}, {"scenarios", results}}.dump(2) << '\n';
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
