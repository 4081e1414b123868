// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/sim/building.h"
#include "mbfuse/sim/renderer.h"
#include "mbfuse/sim/scenario.h"
#include "mbfuse/sim/walkthrough.h"
#include "mbfuse/sim/world_changes.h"

namespace mbfuse {

struct GeneratorOptions {
  std::string scenario = "door_sweep";
  int frames = 0;  ///< 0: the whole scenario at rate_hz; fewer cuts it short.
  uint64_t seed = 1;
  double rate_hz = 30.0;
  PinholeCamera camera = KinectCamera();
  BuildingOptions building;
  RenderOptions render;
  double exposure_s = 0.015;  ///< Used when render.motion_blur_samples > 1.
  /// A kidnapped camera: with cut_at_s > 0, the frames from cut_at_s on show the scenario from
  /// resume_at_s on (the camera jumps to that place between two frames; ground truth stays exact).
  double cut_at_s = 0.0;
  double resume_at_s = 0.0;
  /// A building model file (IFC, glTF, OBJ, PLY: docs/building_models.md) instead of the
  /// synthetic building; the camera then walks through it (`walk`), not `scenario`.
  std::string building_file;
  bool furniture = false;  ///< The file's furniture in the images (not in the model).
  WorldChanges world;      ///< A world that is not its model (plain walls, clutter, model error).
  std::string sensor = "kinect";  ///< The SensorProfile `render` came from (for scenario.json).
  /// Auto-exposure: every exposure_period_s the colour's gain steps to a new value drawn in
  /// [1 - exposure_step, 1 + exposure_step]. 0: a fixed exposure.
  double exposure_step = 0.0;
  double exposure_period_s = 2.0;
  /// The depth image is taken this long after the colour image (a depth-colour time offset);
  /// stamps and ground truth are the colour image's.
  double depth_time_offset_s = 0.0;
  WalkOptions walk;
  /// An IMU on the camera (docs/executables.md, "IMU files"): a model ImuModelNamed knows
  /// ("bmi055", "ideal"), or "" for none. Writes imu.txt, imu.yaml and imu_biases.txt.
  std::string imu_model;
  double imu_rate_hz = 200.0;
  /// Kalibr's T_cam_imu: the IMU 2 cm beside the colour camera, turned as a D435i's IMU is to it
  /// (axes along the camera's).
  Pose3 T_C_I = Pose3(Eigen::Vector3d(-0.02, 0.005, 0.01), Eigen::Quaterniond::Identity());
};

/// The scenario time a frame at sequence time t shows (t itself unless the sequence cuts).
double ScenarioTime(const GeneratorOptions& options, double t_s);

struct GenerationReport {
  int frames = 0;
  std::vector<double> render_ms;  ///< Per frame, rendering only (no PNG writing).
  std::vector<double> frame_ms;   ///< Per frame, rendering and writing.
};

/// The model files of a scene, as docs/executables.md's sequence folder holds them in model/:
/// building.ply (the triangle mesh, labels = materials), building.cao (ViSP wireframe), door.init
/// (3D corners of the scenario's first door, ViSP's initClick format) and door.2d.txt (their pixels
/// in frame 0); for a walk through an imported building, building.init and building.2d.txt
/// (PointsToClick) instead. Returns the clicks' stem ("door", "building"), or "" for none.
std::string WriteModelFolder(const Building& building,
                             const Scenario& scenario,
                             const Pose3& T_M_C0,
                             const PinholeCamera& camera,
                             const std::string& model_folder);

/// Points a user clicks to start the tracker: in M, and their pixels.
struct ClickPoints {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
};
/// Up to `count` corners of the building's wireframe that the camera sees at T_M_C (in front, 0.5-8
/// m away, 20 px inside the image, no surface before them), spread over the image as a person
/// clicks them; none when fewer than 4 are in view.
ClickPoints PointsToClick(const Building& building,
                          const Pose3& T_M_C,
                          const PinholeCamera& camera,
                          int count);

/// Pixel positions of a door's corners seen from T_M_C; throws std::logic_error if a corner is
/// behind the camera, outside the image or hidden (a scenario whose first frame cannot be clicked).
std::vector<Eigen::Vector2d> DoorCornersInImage(const Building& building,
                                                const Door& door,
                                                const Pose3& T_M_C,
                                                const PinholeCamera& camera);

/// Renders a scenario into `folder` (TUM layout, docs/executables.md): rgb/ depth/ rgb.txt
/// depth.txt groundtruth.txt camera.yaml model/ scenario.json. Frame i is stamped i / rate_hz
/// seconds (whole microseconds). `progress(done, total)` is called after each frame.
GenerationReport GenerateSequence(const GeneratorOptions& options,
                                  const std::string& folder,
                                  const std::function<void(int, int)>& progress = {});

/// Stamp of frame i at rate_hz, rounded to whole microseconds (so text files round-trip exactly).
int64_t FrameStampNs(int i, double rate_hz);

}  // namespace mbfuse
