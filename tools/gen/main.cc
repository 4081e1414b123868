// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_gen: renders a synthetic RGB-D sequence of a camera moving through a building whose model
// is known, with exact ground truth (docs/executables.md).
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mbfuse/common/imu_simulator.h"
#include "mbfuse/common/statistics.h"
#include "mbfuse/sim/sequence_generator.h"

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  mbfuse::GeneratorOptions options;
  std::string out;
  bool no_noise = false;
  bool quiet = false;
  std::string names;
  for (const std::string& n : mbfuse::ScenarioNames()) names += (names.empty() ? "" : ", ") + n;
  CLI::App app{"Render a synthetic RGB-D sequence (TUM layout, exact ground truth, ViSP model)."};
  auto* scenario = app.add_option(
      "--scenario", options.scenario, "One of: " + names + " (the synthetic building)");
  auto* building = app.add_option(
      "--building",
      options.building_file,
      "A building model (.ifc, .gltf, .glb, .obj, .ply) to walk through instead: a walk it finds "
      "itself through the rooms and doors of one storey, doors open");
  scenario->excludes(building);
  app.add_option("--storey", options.walk.storey, "--building: the storey, 0 = lowest")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--duration", options.walk.duration_s, "--building: seconds of walk")
      ->check(CLI::PositiveNumber);
  app.add_flag("--furniture",
               options.furniture,
               "--building: the file's furniture in the images, not in the model (clutter)");
  app.add_option("--plain-walls",
                 options.world.plain_wall_fraction,
                 "This share of the wall planes painted plain (little texture), [0, 1]")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--clutter",
                 options.world.clutter_boxes,
                 "Furniture-sized boxes along the corridors' walls, in the images, not the model")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--people",
                 options.world.people,
                 "People crossing the camera's view, spread over the sequence: person-sized boxes "
                 "walking across the free space ahead, in the images, not the model")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--model-wall-offset",
                 options.world.model_wall_offset_m,
                 "The model's --model-error-wall moved this far (m) along its normal; the images "
                 "keep the building as built");
  app.add_option("--model-error-wall",
                 options.world.model_error_wall,
                 "The wall --model-wall-offset moves (a face name of model/building.cao)");
  app.add_option("--model-missing-door",
                 options.world.model_missing_door,
                 "A door the model lacks (door_0 ... door_9): its face goes and its wall closes "
                 "over it in model/building.cao; the images keep the door");
  app.add_flag("--model-extra-wall",
               options.world.model_extra_wall,
               "A wall the model has and the building does not: a 0.5 m partition stub in the "
               "south corridor, in model/building.cao only");
  app.add_option("--sensor", options.sensor, "Sensor profile: kinect (default) or d435")
      ->check(CLI::IsMember({"kinect", "d435"}));
  app.add_option("--exposure-steps",
                 options.exposure_step,
                 "Auto-exposure: the colour's gain steps every 2 s within 1 +- this")
      ->check(CLI::Range(0.0, 0.9));
  app.add_option("--depth-time-offset",
                 options.depth_time_offset_s,
                 "The depth image taken this many seconds after the colour image");
  std::vector<double> lens;
  app.add_option("--lens-distortion",
                 lens,
                 "The colour camera's lens distortion, Brown-Conrady k1[,k2,p1,p2,k3] as OpenCV "
                 "orders it (TUM freiburg1's Kinect: 0.2624,-0.9531,-0.0054,0.0026,1.1633); the "
                 "images are rendered through it and camera.yaml carries it")
      ->expected(1, 5)
      ->delimiter(',');
  app.add_option("--imu",
                 options.imu_model,
                 "An IMU on the camera: " + mbfuse::ImuModelNames() +
                     " (writes imu.txt, imu.yaml, imu_biases.txt; default none)")
      ->check([](const std::string& name) {
        return mbfuse::ImuModelNamed(name) ? std::string()
                                           : "known IMU models: " + mbfuse::ImuModelNames();
      });
  app.add_option("--imu-rate", options.imu_rate_hz, "--imu: readings per second")
      ->check(CLI::PositiveNumber);
  app.add_option("--out", out, "Output folder (created)")->required();
  app.add_option("--frames", options.frames, "Frames to render (default: the whole scenario)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--seed", options.seed, "Seed of every noise draw and of the hand-held shake");
  app.add_option("--rate", options.rate_hz, "Frame rate, Hz")->check(CLI::PositiveNumber);
  app.add_option("--motion-blur",
                 options.render.motion_blur_samples,
                 "Renders averaged over the exposure (1 = no blur)")
      ->check(CLI::Range(1, 32));
  app.add_option(
         "--cut-at",
         options.cut_at_s,
         "A kidnapped camera: at this time (s) the sequence cuts to the scenario at --resume-at")
      ->check(CLI::PositiveNumber);
  app.add_option("--resume-at", options.resume_at_s, "Where the cut resumes the scenario (s)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--no-noise", no_noise, "Ideal images and exact depth (for tests)");
  app.add_flag("--quiet", quiet, "No progress line");
  CLI11_PARSE(app, argc, argv);
  if (options.building_file.empty() && scenario->count() == 0) {
    std::fprintf(stderr, "mbfuse_gen: give --scenario NAME or --building FILE\n");
    return 1;
  }
  const std::string what = options.building_file.empty() ? options.scenario : "walkthrough";
  const int blur = options.render.motion_blur_samples;
  options.render = mbfuse::SensorProfile(options.sensor);
  options.render.motion_blur_samples = blur;
  options.render.noise = !no_noise;
  for (size_t i = 0; i < lens.size(); ++i) options.camera.distortion[i] = lens[i];
  try {
    const mbfuse::GenerationReport report =
        mbfuse::GenerateSequence(options, out, [&](int done, int total) {
          if (quiet)
            return;
          if (done % 10 == 0 || done == total) {
            std::fprintf(stderr, "\rmbfuse_gen: %s frame %d/%d", what.c_str(), done, total);
            if (done == total)
              std::fprintf(stderr, "\n");
          }
        });
    const mbfuse::SampleSummary render = mbfuse::Summarize(report.render_ms);
    std::printf("%s: %d frames in %s; render ms median %.1f p95 %.1f\n",
                what.c_str(),
                report.frames,
                out.c_str(),
                render.median,
                render.p95);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_gen: %s\n", e.what());
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
