// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/sim/sequence_generator.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "mbfuse/common/atomic_file.h"
#include "mbfuse/common/imu_simulator.h"
#include "mbfuse/common/random.h"
#include "mbfuse/common/stopwatch.h"
#include "mbfuse/io/imu_file.h"
#include "mbfuse/io/tum_sequence.h"

namespace mbfuse {
namespace fs = std::filesystem;

int64_t FrameStampNs(int i, double rate_hz) { return std::llround(i * 1e6 / rate_hz) * 1000; }

namespace {

enum class Sight { kVisible, kOutOfView, kHidden };

// Whether the camera at T_M_C sees p_M: in front (beyond 0.1 m), margin_px inside the image, and
// no surface of the building's mesh clearly before it. Sets *uv to its pixel.
Sight SightOf(const TriangleIndex& index,
              const Pose3& T_M_C,
              const PinholeCamera& camera,
              const Eigen::Vector3d& p_M,
              double margin_px,
              Eigen::Vector2d* uv) {
  const Eigen::Vector3d p_C = T_M_C.Inverse() * p_M;
  *uv = camera.Project(p_C);
  if (p_C.z() <= 0.1 || uv->x() < margin_px || uv->y() < margin_px ||
      uv->x() > camera.width - 1 - margin_px || uv->y() > camera.height - 1 - margin_px)
    return Sight::kOutOfView;
  const Eigen::Vector3d direction = p_M - T_M_C.translation();
  const RayHit hit = index.Intersect(T_M_C.translation(), direction, 2.0);
  return hit.hit && hit.distance < 1.0 - 0.02 / direction.norm() ? Sight::kHidden : Sight::kVisible;
}

}  // namespace

std::vector<Eigen::Vector2d> DoorCornersInImage(const Building& building,
                                                const Door& door,
                                                const Pose3& T_M_C,
                                                const PinholeCamera& camera) {
  const TriangleIndex index(building.mesh);
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector3d& corner_M : door.corners) {
    Eigen::Vector2d uv;
    switch (SightOf(index, T_M_C, camera, corner_M, 5.0, &uv)) {
      case Sight::kOutOfView:
        throw std::logic_error(door.name + " is not fully in view in the first frame");
      case Sight::kHidden:
        throw std::logic_error(door.name + " has a hidden corner in the first frame");
      case Sight::kVisible:
        pixels.push_back(uv);
    }
  }
  return pixels;
}

ClickPoints PointsToClick(const Building& building,
                          const Pose3& T_M_C,
                          const PinholeCamera& camera,
                          int count) {
  const TriangleIndex index(building.mesh);
  ClickPoints visible;
  for (const Eigen::Vector3d& p_M : building.wireframe.points) {
    const double z = (T_M_C.Inverse() * p_M).z();
    Eigen::Vector2d uv;
    // Nobody clicks what they cannot see, or what is too near or far to place well.
    if (z >= 0.5 && z <= 8.0 && SightOf(index, T_M_C, camera, p_M, 20.0, &uv) == Sight::kVisible) {
      visible.points.push_back(p_M);
      visible.pixels.push_back(uv);
    }
  }
  // Spread over the image, as a person clicks: the one nearest the centre, then each time the one
  // farthest from those chosen.
  ClickPoints chosen;
  if (visible.points.size() < 4)
    return chosen;
  const std::vector<Eigen::Vector2d>& pixels = visible.pixels;
  const Eigen::Vector2d centre(camera.cx, camera.cy);
  std::vector<double> nearest(pixels.size(), std::numeric_limits<double>::infinity());
  size_t next = 0;
  for (size_t i = 1; i < pixels.size(); ++i)
    if ((pixels[i] - centre).norm() < (pixels[next] - centre).norm())
      next = i;
  while (static_cast<int>(chosen.points.size()) < count) {
    chosen.points.push_back(visible.points[next]);
    chosen.pixels.push_back(pixels[next]);
    for (size_t i = 0; i < pixels.size(); ++i)
      nearest[i] = std::min(nearest[i], (pixels[i] - pixels[next]).norm());
    next = static_cast<size_t>(std::max_element(nearest.begin(), nearest.end()) - nearest.begin());
    if (nearest[next] < 30.0)
      break;  // The rest are next to points already chosen.
  }
  return chosen.points.size() >= 4 ? chosen : ClickPoints{};
}

std::string WriteModelFolder(const Building& building,
                             const Scenario& scenario,
                             const Pose3& T_M_C0,
                             const PinholeCamera& camera,
                             const std::string& model_folder) {
  fs::create_directories(model_folder);
  const fs::path dir(model_folder);
  WritePly((dir / "building.ply").string(), building.mesh);
  WriteCao((dir / "building.cao").string(), building.wireframe);
  if (scenario.init_door < 0) {
    // A walk through an imported building has no door: the clicks are corners of the model in
    // view, ViSP's <model>.init beside the .cao (none when fewer than 4 are in view).
    const ClickPoints clicks = PointsToClick(building, T_M_C0, camera, 6);
    if (clicks.points.empty())
      return "";
    WriteVispInitFile((dir / "building.init").string(), clicks.points);
    WriteImagePoints((dir / "building.2d.txt").string(), clicks.pixels);
    return "building";
  }
  const Door& door = building.doors.at(static_cast<size_t>(scenario.init_door));
  WriteVispInitFile((dir / "door.init").string(), {door.corners.begin(), door.corners.end()});
  WriteImagePoints((dir / "door.2d.txt").string(),
                   DoorCornersInImage(building, door, T_M_C0, camera));
  return "door";
}

namespace {

/// The shortest decimal that reads back as `value` exactly.
std::string ShortestDecimal(double value) {
  char text[32];
  const std::to_chars_result end = std::to_chars(text, text + sizeof(text), value);
  return std::string(text, end.ptr);
}

/// The sensor's depth noise as the pipeline config mbfuse_run reads beside a recording
/// (sensor.yaml): the odometry's covariance then models the sensor the frames were rendered with.
void WriteSensorFile(const RenderOptions& render, const std::string& folder) {
  std::ofstream out(fs::path(folder) / "sensor.yaml");
  out << "# The depth noise these frames were rendered with (mbfuse_gen, scenario.json's render).\n"
         "# mbfuse_run and mbfuse_bench read this file before --config and --set.\n"
         "odometry:\n  depth_sigma_coefficient: "
      << ShortestDecimal(render.depth.axial_sigma_coefficient) << '\n';
}

/// What WorldChanges did; null when nothing was asked (the earlier sequences' scenario.json).
nlohmann::json DescribeWorld(const WorldChanges& w, const WorldChangeReport& done) {
  if (!w.Any())
    return nullptr;
  nlohmann::json boxes = nlohmann::json::array();
  for (const ClutterBox& box : done.boxes)
    boxes.push_back({{"corner_m", {box.corner.x(), box.corner.y(), box.corner.z()}},
                     {"size_m", {box.size.x(), box.size.y(), box.size.z()}}});
  nlohmann::json people = nlohmann::json::array();
  for (const Person& p : done.people)
    people.push_back({{"from_m", {p.from.x(), p.from.y(), p.from.z()}},
                      {"to_m", {p.to.x(), p.to.y(), p.to.z()}},
                      {"start_s", p.start_s},
                      {"end_s", p.end_s},
                      {"size_m", {p.size.x(), p.size.y(), p.size.z()}}});
  return {
      {"people_in_images_not_in_model", people},
      {"plain_wall_fraction", w.plain_wall_fraction},
      {"plain_wall_planes", done.plain_wall_planes},
      {"wall_planes", done.wall_planes},
      {"clutter_boxes_in_images_not_in_model", boxes},
      {"model_wall_offset_m", w.model_wall_offset_m},
      {"model_error_wall",
       w.model_wall_offset_m != 0.0 ? nlohmann::json(w.model_error_wall) : nlohmann::json(nullptr)},
      {"model_faces_moved", done.moved_faces},
      {"model_missing_door",
       w.model_missing_door.empty() ? nlohmann::json(nullptr)
                                    : nlohmann::json(w.model_missing_door)},
      {"model_extra_wall_faces", done.extra_wall_faces}};
}

nlohmann::json DescribeRun(const GeneratorOptions& o,
                           const Scenario& scenario,
                           int frames,
                           const Building& building,
                           const std::string& clicks,
                           const WorldChangeReport& world) {
  const RenderOptions& r = o.render;
  const DepthNoiseOptions& d = r.depth;
  const BuildingOptions& b = o.building;
  const PinholeCamera& c = o.camera;
  nlohmann::json doors = nlohmann::json::array();
  for (const Door& door : building.doors) {
    nlohmann::json corners = nlohmann::json::array();
    for (const auto& p : door.corners) corners.push_back({p.x(), p.y(), p.z()});
    doors.push_back({{"name", door.name}, {"corners_m", corners}});
  }
  nlohmann::json described_building;
  if (!o.building_file.empty()) {
    const Storey& storey = building.storeys.at(static_cast<size_t>(o.walk.storey));
    described_building = {{"file", o.building_file},
                          {"storey", storey.name},
                          {"storey_elevation_m", storey.elevation_m},
                          {"furniture_in_images", o.furniture},
                          {"wireframe_faces", building.wireframe.faces.size()}};
  } else {
    described_building = {{"length_m", b.length_m},
                          {"width_m", b.width_m},
                          {"corridor_width_m", b.corridor_width_m},
                          {"height_m", b.height_m},
                          {"door_width_m", b.door_width_m},
                          {"door_height_m", b.door_height_m},
                          {"door_depth_m", b.door_depth_m},
                          {"doors", doors}};
  }
  described_building["triangles"] = building.mesh.triangles.size();
  nlohmann::json files = {{"mesh", "model/building.ply"}, {"wireframe", "model/building.cao"}};
  nlohmann::json init_door = nullptr;
  if (!clicks.empty()) {
    files["init_points_3d"] = "model/" + clicks + ".init";
    files["init_points_2d"] = "model/" + clicks + ".2d.txt";
  }
  if (scenario.init_door >= 0)  // A walk through an imported building has no door to click.
    init_door = building.doors.at(static_cast<size_t>(scenario.init_door)).name;
  return {
      {"generator", "mbfuse_gen"},
      {"scenario", scenario.name},
      {"description", scenario.description},
      {"seed", o.seed},
      {"frames", frames},
      {"rate_hz", o.rate_hz},
      {"duration_s", frames / o.rate_hz},
      {"cut",
       o.cut_at_s > 0.0 ? nlohmann::json{{"at_s", o.cut_at_s}, {"resume_at_s", o.resume_at_s}}
                        : nlohmann::json(nullptr)},
      {"frame_convention", "groundtruth.txt holds T_M_C (camera optical frame in the model frame)"},
      {"camera",
       {{"width", c.width},
        {"height", c.height},
        {"fx", c.fx},
        {"fy", c.fy},
        {"cx", c.cx},
        {"cy", c.cy},
        {"distortion", c.distortion},
        {"depth_scale", c.depth_scale}}},
      {"building", described_building},
      {"world", DescribeWorld(o.world, world)},
      {"init_door", init_door},
      {"render",
       {{"sensor", o.sensor},
        {"noise", r.noise},
        {"image_noise_sigma", r.image_noise_sigma},
        {"shot_noise", r.shot_noise},
        {"vignetting", r.vignetting},
        {"exposure_step", o.exposure_step},
        {"exposure_period_s", o.exposure_period_s},
        {"depth_time_offset_s", o.depth_time_offset_s},
        {"motion_blur_samples", r.motion_blur_samples},
        {"exposure_s", o.exposure_s},
        {"texture_seed", r.texture_seed},
        {"depth_noise",
         {{"model", "sigma_z = c z^2 (Khoshelham & Elberink 2012), disparity quantisation"},
          {"axial_sigma_coefficient", d.axial_sigma_coefficient},
          {"baseline_m", d.baseline_m},
          {"disparity_subpixel_steps", d.disparity_subpixel_steps},
          {"min_depth_m", d.min_depth_m},
          {"max_depth_m", d.max_depth_m},
          {"grazing_start_deg", d.grazing_start_deg},
          {"grazing_end_deg", d.grazing_end_deg},
          {"discontinuity_m", d.discontinuity_m},
          {"discontinuity_dropout", d.discontinuity_dropout},
          {"flying_pixel_fraction", d.flying_pixel_fraction},
          {"dark_level", d.dark_level},
          {"dark_dropout", d.dark_dropout}}}}},
      {"files", files},
  };
}

/// The colour's gain at time t: a new value every exposure_period_s, drawn from the seed.
/// Simulates the IMU along the camera's path over [0, duration_s] and writes imu.txt, imu.yaml and
/// the true biases (imu_biases.txt: t_ns, b_g, b_a); returns scenario.json's "imu" (null: none).
nlohmann::json WriteImu(const GeneratorOptions& o,
                        const Scenario& scenario,
                        double duration_s,
                        const std::string& folder) {
  if (o.imu_model.empty()) {
    return nullptr;
  }
  const std::optional<ImuModel> model = ImuModelNamed(o.imu_model);
  if (!model) {
    throw std::invalid_argument("unknown IMU model '" + o.imu_model +
                                "' (known: " + ImuModelNames() + ")");
  }
  if (o.cut_at_s > 0.0) {
    throw std::invalid_argument(
        "an IMU cannot be simulated across a cut: a kidnapped camera's "
        "jump has no acceleration an IMU could measure");
  }
  if (!(o.imu_rate_hz > 0.0)) {
    throw std::invalid_argument("imu_rate_hz must be positive");
  }
  const Pose3 T_C_I = o.T_C_I;
  const SimulatedImu imu =
      SimulateImu([&](double t) { return ScenarioPose(scenario, t, o.seed) * T_C_I; },
                  0.0,
                  duration_s,
                  o.imu_rate_hz,
                  *model,
                  MixBits(o.seed * 0x51ED27ULL + 0x1A2B3C));
  WriteImuCsv((fs::path(folder) / "imu.txt").string(), imu.samples);
  ImuCalibration calibration;
  calibration.noise = model->noise;
  calibration.T_C_I = T_C_I;
  calibration.update_rate_hz = o.imu_rate_hz;
  WriteImuCalibration((fs::path(folder) / "imu.yaml").string(), calibration);
  std::ostringstream biases;
  biases << "# t_ns b_g_x b_g_y b_g_z [rad/s] b_a_x b_a_y b_a_z [m/s^2]: the simulated biases\n";
  biases << std::setprecision(9);
  for (std::size_t k = 0; k < imu.samples.size(); ++k) {
    biases << imu.samples[k].t_ns << ' ' << imu.gyro_bias[k].transpose() << ' '
           << imu.accel_bias[k].transpose() << '\n';
  }
  WriteFileAtomically((fs::path(folder) / "imu_biases.txt").string(), biases.str());
  const auto vector = [](const Eigen::Vector3d& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
  return {{"model", model->name},
          {"rate_hz", o.imu_rate_hz},
          {"files",
           {{"readings", "imu.txt"}, {"calibration", "imu.yaml"}, {"biases", "imu_biases.txt"}}},
          {"T_cam_imu",
           {{"translation", vector(T_C_I.translation())},
            {"quaternion_xyzw",
             {T_C_I.rotation().x(),
              T_C_I.rotation().y(),
              T_C_I.rotation().z(),
              T_C_I.rotation().w()}}}},
          {"initial_gyro_bias", vector(imu.gyro_bias.front())},
          {"initial_accel_bias", vector(imu.accel_bias.front())}};
}

double ExposureGain(const GeneratorOptions& o, double t_s) {
  if (o.exposure_step <= 0.0)
    return 1.0;
  const auto period = static_cast<uint64_t>(std::floor(t_s / o.exposure_period_s));
  SplitMix64 rng(MixBits(o.seed ^ (0xE3905ull + period * 0x9E37ull)));
  return 1.0 + o.exposure_step * (2.0 * rng.Uniform() - 1.0);
}

}  // namespace

double ScenarioTime(const GeneratorOptions& o, double t_s) {
  return o.cut_at_s > 0.0 && t_s >= o.cut_at_s ? t_s - o.cut_at_s + o.resume_at_s : t_s;
}

GenerationReport GenerateSequence(const GeneratorOptions& o,
                                  const std::string& folder,
                                  const std::function<void(int, int)>& progress) {
  if (!(o.rate_hz > 0.0))
    throw std::invalid_argument("rate_hz must be positive");
  if (o.frames < 0)
    throw std::invalid_argument("frames must not be negative");
  const bool imported = !o.building_file.empty();
  Building building =
      imported ? BuildingFromImport(o.building_file, o.furniture) : MakeBuilding(o.building);
  WorldChangeReport world = ApplyWorldChanges(o.world, o.seed, &building);
  const Scenario scenario =
      imported ? MakeWalkThrough(building, o.walk) : MakeScenario(o.scenario, building);
  if (o.cut_at_s < 0.0 ||
      (o.cut_at_s > 0.0 && (o.cut_at_s >= scenario.duration_s() || o.resume_at_s < 0.0 ||
                            o.resume_at_s >= scenario.duration_s())))
    throw std::invalid_argument("the cut (" + std::to_string(o.cut_at_s) + " s -> " +
                                std::to_string(o.resume_at_s) + " s) must lie within the " +
                                std::to_string(scenario.duration_s()) + " s of " + o.scenario);
  const double duration =
      o.cut_at_s > 0.0 ? o.cut_at_s + scenario.duration_s() - o.resume_at_s : scenario.duration_s();
  const int whole = static_cast<int>(std::floor(duration * o.rate_hz)) + 1;
  const int frames = o.frames > 0 ? std::min(o.frames, whole) : whole;

  const Renderer renderer(building, o.camera, o.render);
  world.people = PlacePeople(o.world.people, scenario, o.seed, renderer.index());
  TumSequenceWriter writer(folder, o.camera);
  const std::string clicks = WriteModelFolder(building,
                                              scenario,
                                              ScenarioPose(scenario, 0.0, o.seed),
                                              o.camera,
                                              (fs::path(folder) / "model").string());
  nlohmann::json run = DescribeRun(o, scenario, frames, building, clicks, world);
  // Readings a little past the last frame, so that the last frame's step is covered.
  const nlohmann::json imu =
      WriteImu(o, scenario, FrameStampNs(frames - 1, o.rate_hz) * 1e-9 + 0.05, folder);
  if (!imu.is_null()) {
    run["imu"] = imu;
  }
  std::ofstream(fs::path(folder) / "scenario.json") << run.dump(2) << '\n';
  WriteSensorFile(o.render, folder);

  GenerationReport report;
  std::vector<StampedPose> groundtruth;
  for (int i = 0; i < frames; ++i) {
    const Stopwatch frame_time;
    const int64_t t_ns = FrameStampNs(i, o.rate_hz);
    const double t = ScenarioTime(o, t_ns * 1e-9);
    const Pose3 T_M_C = ScenarioPose(scenario, t, o.seed);
    std::vector<Pose3> exposure;
    for (int k = 0; o.render.motion_blur_samples > 1 && k < o.render.motion_blur_samples; ++k) {
      const double offset = (k / (o.render.motion_blur_samples - 1.0) - 0.5) * o.exposure_s;
      exposure.push_back(ScenarioPose(scenario, t + offset, o.seed));
    }
    const uint64_t frame_seed = MixBits(o.seed * 1000003 + static_cast<uint64_t>(i));
    const MovingSurfaces people = PeopleAt(world.people, t);
    RenderedFrame frame =
        renderer.Render(T_M_C, frame_seed, false, exposure, ExposureGain(o, t), &people);
    if (o.depth_time_offset_s != 0.0) {
      const double t_depth = std::max(0.0, t + o.depth_time_offset_s);
      const MovingSurfaces people_then = PeopleAt(world.people, t_depth);
      frame.depth_m =
          renderer
              .Render(
                  ScenarioPose(scenario, t_depth, o.seed), frame_seed, false, {}, 1.0, &people_then)
              .depth_m;
    }
    report.render_ms.push_back(frame_time.ElapsedMs());
    writer.Write(t_ns, frame.bgr, frame.depth_m);
    groundtruth.push_back({t_ns, T_M_C, Matrix6d::Zero()});
    report.frame_ms.push_back(frame_time.ElapsedMs());
    if (progress)
      progress(i + 1, frames);
  }
  writer.WriteGroundTruth(groundtruth);
  report.frames = frames;
  return report;
}

}  // namespace mbfuse
