// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model_tracker/model_tracker.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mbfuse/common/statistics.h"
#include "mbfuse/io/visp_castle_sequence.h"
#include "mbfuse/model/tin_to_polygon.h"
#include "mbfuse/sim/sequence_generator.h"
#include "mbfuse/sim/walkthrough.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

using testing::TempDir;

RgbdFrame Render(const Renderer& renderer, const Pose3& pose, int64_t t_ns = 0) {
  RgbdFrame frame;
  const RenderedFrame r = renderer.Render(pose, static_cast<uint64_t>(t_ns % 1000003));
  frame.t_ns = t_ns;
  frame.bgr = r.bgr;
  frame.depth_m = r.depth_m;
  frame.camera = renderer.camera();
  return frame;
}

double DistanceToSegment(const Eigen::Vector2d& p,
                         const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double t = std::clamp((p - a).dot(d) / std::max(d.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + t * d - p).norm();
}

// Projected model edges that lie in front of the camera (clipped at z = 0.1 m), from our geometry.
std::vector<std::array<Eigen::Vector2d, 2>> FrontSegments(const PolygonModel& model,
                                                          const Pose3& T_M_C,
                                                          const PinholeCamera& camera) {
  std::vector<std::array<Eigen::Vector2d, 2>> segments;
  const Pose3 T_C_M = T_M_C.Inverse();
  for (const auto& edge : model.Edges()) {
    Eigen::Vector3d a = T_C_M.rotation() * model.points[edge[0]] + T_C_M.translation();
    Eigen::Vector3d b = T_C_M.rotation() * model.points[edge[1]] + T_C_M.translation();
    if (a.z() < 0.1 && b.z() < 0.1)
      continue;
    if (a.z() < 0.1)
      a += (0.1 - a.z()) / (b.z() - a.z()) * (b - a);
    if (b.z() < 0.1)
      b += (0.1 - b.z()) / (a.z() - b.z()) * (a - b);
    segments.push_back({camera.Project(a), camera.Project(b)});
  }
  return segments;
}

// The fraction of moving-edge sites that lie on no in-front model edge.
double SitesOffFrontEdges(const ModelTracker& tracker,
                          const PolygonModel& model,
                          const Pose3& pose,
                          const PinholeCamera& camera,
                          int* sites) {
  const auto front = FrontSegments(model, pose, camera);
  const std::vector<Eigen::Vector2d> all = tracker.MovingEdgeSites();
  *sites = static_cast<int>(all.size());
  int off = 0;
  for (const Eigen::Vector2d& site : all) {
    double best = 1e9;
    for (const auto& s : front) best = std::min(best, DistanceToSegment(site, s[0], s[1]));
    off += best > 10.0;  // Beyond the search range of a correct edge.
  }
  return all.empty() ? 0.0 : off / static_cast<double>(all.size());
}

TEST(ModelTrackerTest, NoEdgeBehindTheCameraIsSampled) {
  // In the south corridor looking east towards the doors: the west end is 6 m behind the camera.
  TempDir dir;
  const Building building = MakeBuilding();
  WriteCao(dir / "building.cao", building.wireframe);
  const PinholeCamera camera = KinectCamera();
  RenderOptions render;
  render.noise = false;
  const Renderer renderer(building, camera, render);
  const Pose3 pose(Eigen::Vector3d(6.0, 1.6, 1.4), LookRotation(-30.0, -5.0));
  const RgbdFrame frame = Render(renderer, pose);

  ModelTracker clipped(dir / "building.cao", camera);
  clipped.InitFromPose(frame, pose);
  const TrackResult result = clipped.Track(frame, pose);
  EXPECT_TRUE(result.valid()) << ToString(result.status) << ": " << result.reason;
  int sites = 0;
  EXPECT_EQ(SitesOffFrontEdges(clipped, building.wireframe, pose, camera, &sites), 0.0);
  EXPECT_GT(sites, 100);

  // The fault, reproduced with ViSP's defaults (no clipping): sites on ghosts of the edges behind.
  ModelTrackerOptions visp_defaults;
  visp_defaults.clipping = false;
  ModelTracker unclipped(dir / "building.cao", camera, visp_defaults);
  unclipped.InitFromPose(frame, pose);
  unclipped.Track(frame, pose);
  EXPECT_GT(SitesOffFrontEdges(unclipped, building.wireframe, pose, camera, &sites), 0.05);
}

TEST(ModelTrackerTest, InitialisesFromTheClickedDoorCorners) {
  TempDir dir;
  GeneratorOptions options;
  options.scenario = "hallway";
  options.frames = 1;
  options.render.noise = false;
  GenerateSequence(options, dir.str());
  const std::vector<Eigen::Vector3d> corners = ReadVispInitFile(dir / "model/door.init");
  const std::vector<Eigen::Vector2d> clicks = ReadImagePoints(dir / "model/door.2d.txt");
  const Building building = MakeBuilding();
  const Pose3 truth = ScenarioPose(MakeScenario("hallway", building), 0.0, options.seed);
  RenderOptions render;
  render.noise = false;
  const Renderer renderer(building, KinectCamera(), render);
  const RgbdFrame frame = Render(renderer, truth);
  ModelTracker tracker(dir / "model/building.cao", KinectCamera());
  const Pose3 found = tracker.InitFromPoints(frame, corners, clicks);
  EXPECT_LT((found.translation() - truth.translation()).norm(), 0.01);
  EXPECT_LT(found.rotation().angularDistance(truth.rotation()), 0.2 * M_PI / 180.0);
  const TrackResult result = tracker.Track(frame);
  ASSERT_TRUE(result.valid()) << result.reason;
  EXPECT_LT((result.pose->T_M_C.translation() - truth.translation()).norm(), 0.02);
  MBFUSE_EXPECT_THROW_WITH(tracker.InitFromPoints(frame, {corners[0]}, {clicks[0]}),
                           std::invalid_argument,
                           "at least 4");
}

TEST(ModelTrackerTest, BadFramesGiveAStatusNeverAnException) {
  TempDir dir;
  const Building building = MakeBuilding();
  WriteCao(dir / "building.cao", building.wireframe);
  const PinholeCamera camera = KinectCamera();
  ModelTracker tracker(dir / "building.cao", camera);
  RgbdFrame black;
  black.bgr = cv::Mat::zeros(camera.height, camera.width, CV_8UC3);
  black.depth_m = cv::Mat::zeros(camera.height, camera.width, CV_32FC1);
  EXPECT_EQ(tracker.Track(black).status, TrackStatus::kNotInitialized);
  const Pose3 pose(Eigen::Vector3d(6.0, 1.2, 1.4), LookRotation(-30.0, 0.0));
  tracker.InitFromPose(black, pose);
  const TrackResult lost = tracker.Track(black, pose);
  EXPECT_FALSE(lost.valid());
  EXPECT_FALSE(lost.reason.empty());
  RgbdFrame small;
  small.bgr = cv::Mat::zeros(240, 320, CV_8UC3);
  EXPECT_EQ(tracker.Track(small, pose).status, TrackStatus::kBadInput);
  // Facing the plain west wall from 1.2 m: nothing of the model in view.
  const Pose3 blank(Eigen::Vector3d(1.2, 6.0, 1.4), LookRotation(180.0, 0.0));
  EXPECT_EQ(tracker.Track(black, blank).status, TrackStatus::kModelNotInView);
  MBFUSE_EXPECT_THROW_WITH(
      ModelTracker(dir / "missing.cao", camera), std::runtime_error, "missing.cao");
}

TEST(ModelTrackerTest, ReacquiresTheDoorFromTheHintAfterItWasOutOfView) {
  // door_sweep: the door leaves the view around t = 4 s and returns around t = 9.5 s. Hints are
  // ground truth plus a fuser-sized error, as the pipeline gives them.
  TempDir dir;
  const Building building = MakeBuilding();
  WriteCao(dir / "building.cao", building.wireframe);
  const PinholeCamera camera = KinectCamera();
  const Renderer renderer(building, camera, RenderOptions{});
  const Scenario scenario = MakeScenario("door_sweep", building);
  ModelTracker tracker(dir / "building.cao", camera);
  tracker.InitFromPose(Render(renderer, ScenarioPose(scenario, 0.0, 1)),
                       ScenarioPose(scenario, 0.0, 1));
  int invalid = 0;
  double reacquired_at = -1.0;
  bool was_lost = false;
  for (double t = 0.0; t < 12.0; t += 0.2) {
    const Pose3 truth = ScenarioPose(scenario, t, 1);
    const Pose3 hint =
        PosePlus(truth, (Vector6d() << 0.01, -0.005, 0.008, 0.003, -0.002, 0.004).finished());
    const TrackResult result =
        tracker.Track(Render(renderer, truth, static_cast<int64_t>(t * 1e9)), hint);
    invalid += !result.valid();
    if (!result.valid() && t > 3.0)
      was_lost = true;
    if (result.valid() && was_lost && reacquired_at < 0.0)
      reacquired_at = t;
    if (result.valid()) {
      EXPECT_LT((result.pose->T_M_C.translation() - truth.translation()).norm(), 0.10)
          << "t = " << t;
    }
  }
  EXPECT_GT(invalid, 10);  // About 3-10 s: the door is out of view, no pose is claimed.
  EXPECT_GT(reacquired_at, 8.0);
  EXPECT_LT(reacquired_at, 11.0);
}

// A building of 920 faces (the hallway's model tiled, 20 copies on each of 2 storeys): ViSP
// holds only the part near the camera, taken again as the camera walks, and tracks as well as
// with the hallway's model alone (the world rendered is the hallway alone).
TEST(ModelTrackerTest, TracksABigBuildingByThePartNearTheCamera) {
  TempDir dir;
  const Building building = MakeBuilding();
  WriteCao(dir / "hallway.cao", building.wireframe);
  const PolygonModel tiled = TiledModel(building.wireframe, 20, 2, 1.0, 0.0);
  WriteCao(dir / "tiled.cao", tiled);
  const PinholeCamera camera = KinectCamera();
  const Renderer renderer(building, camera, RenderOptions{});
  const Scenario scenario = MakeScenario("hallway", building);
  ModelTracker alone(dir / "hallway.cao", camera);
  ModelTracker big(dir / "tiled.cao", camera);
  const Pose3 start = ScenarioPose(scenario, 0.0, 1);
  const RgbdFrame first = Render(renderer, start);
  alone.InitFromPose(first, start);
  big.InitFromPose(first, start);
  EXPECT_EQ(alone.tracked_faces(), static_cast<int>(building.wireframe.faces.size()));
  EXPECT_EQ(alone.parts_taken(), 0);
  int valid_alone = 0, valid_big = 0, frames = 0;
  double worst_alone = 0.0, worst_big = 0.0;
  for (double t = 0.25; t < 14.0; t += 0.25, ++frames) {
    const Pose3 truth = ScenarioPose(scenario, t, 1);
    const Pose3 hint =
        PosePlus(truth, (Vector6d() << 0.01, -0.005, 0.008, 0.003, -0.002, 0.004).finished());
    const RgbdFrame frame = Render(renderer, truth, static_cast<int64_t>(t * 1e9));
    const TrackResult a = alone.Track(frame, hint);
    const TrackResult b = big.Track(frame, hint);
    valid_alone += a.valid();
    valid_big += b.valid();
    if (a.valid())
      worst_alone =
          std::max(worst_alone, (a.pose->T_M_C.translation() - truth.translation()).norm());
    if (b.valid())
      worst_big = std::max(worst_big, (b.pose->T_M_C.translation() - truth.translation()).norm());
    // Of one storey only: the ceiling above the camera hides the storey over it.
    EXPECT_LE(big.tracked_faces(), static_cast<int>(tiled.faces.size()) / 6) << "t = " << t;
  }
  const double walked =
      (ScenarioPose(scenario, 14.0, 1).translation() - start.translation()).norm();
  std::cout << "valid: " << valid_alone << " alone, " << valid_big << " in the big building of "
            << frames << "; " << big.parts_taken() << " parts over " << walked << " m, "
            << big.tracked_faces() << " of " << tiled.faces.size()
            << " faces in the last; worst error " << worst_alone << " m alone, " << worst_big
            << " m big\n";
  EXPECT_GE(valid_big, valid_alone - frames / 10);
  EXPECT_LT(worst_big, std::max(0.05, worst_alone + 0.02));
  EXPECT_GE(big.parts_taken(), 2);  // The first part, and another after 5 m.
}

TEST(ModelTrackerTest, NoSiteIsSearchedOnAnEdgeBehindAWall) {
  // Inside a real building (TallBuilding, five storeys of rooms), ViSP's visibility test projects
  // the edges of the rooms behind the walls and of the storeys above, and searches for them in
  // the texture in front. With drop_hidden_sites those sites are gone before the search: at the
  // tracked pose, our own occlusion test (FaceOcclusion, in the covariance; not the ray casts
  // that dropped them) finds almost none of the matched sites hidden.
  TempDir dir;
  const Building building =
      BuildingFromImport(std::string(MBFUSE_SOURCE_DIR) + "/tests/data/buildings/TallBuilding.ifc");
  WriteCao(dir / "building.cao", building.wireframe);
  RenderOptions render;
  render.noise = false;
  const Renderer renderer(building, KinectCamera(), render);
  WalkOptions walk_options;
  walk_options.duration_s = 10;
  const Scenario walk = MakeWalkThrough(building, walk_options);
  int frames_with_hidden_edges = 0;
  for (const double t : {0.0, 3.0, 6.0}) {
    const Pose3 truth = ScenarioPose(walk, t, 1);
    const RgbdFrame frame = Render(renderer, truth);
    auto track = [&](bool drop) {
      ModelTrackerOptions options;
      options.drop_hidden_sites = drop;
      options.max_jump_m = 0.2;  // Judge the sites, not the gates.
      ModelTracker tracker(dir / "building.cao", KinectCamera(), options);
      tracker.InitFromPose(frame, truth);
      return tracker.Track(frame, truth);
    };
    const TrackResult kept = track(false);
    const TrackResult dropped = track(true);
    EXPECT_EQ(kept.culled_sites, 0);
    if (kept.hidden_sites < 50)
      continue;  // Nothing behind a wall in view here.
    ++frames_with_hidden_edges;
    EXPECT_GT(dropped.culled_sites, kept.hidden_sites / 2) << "t = " << t;
    EXPECT_LT(dropped.hidden_sites, 0.05 * std::max(1, dropped.information_sites))
        << "t = " << t << ": " << dropped.hidden_sites << " hidden of "
        << dropped.information_sites;
  }
  EXPECT_GE(frames_with_hidden_edges, 1);
}

TEST(ModelTrackerTest, TracksWithTheModelConvertedFromTheMesh) {
  // The paper's 2.3 round trip: triangle mesh -> tin2poly -> .cao / .wrl -> ViSP loads and tracks,
  // as well as with the generator's wireframe, at the default gates. Converted exactly, the door
  // recesses' back edges project a few pixels inside the openings and ViSP settles 9 cm off
  // (measured; kept below as the reason flattening exists).
  TempDir dir;
  const Building building = MakeBuilding();
  TinToPolygonOptions flatten;
  flatten.flatten_relief_m = 0.15;
  const PolygonModel converted = TinToPolygon(building.mesh, flatten);
  WriteCao(dir / "converted.cao", converted);
  WriteWrl(dir / "converted.wrl", converted);
  WriteCao(dir / "exact.cao", TinToPolygon(building.mesh));
  WriteCao(dir / "wireframe.cao", building.wireframe);
  RenderOptions render;
  render.noise = false;
  const Renderer renderer(building, KinectCamera(), render);
  const Pose3 truth = ScenarioPose(MakeScenario("door_sweep", building), 0.0, 1);
  const RgbdFrame frame = Render(renderer, truth);
  auto error_m = [&](const std::string& file, const ModelTrackerOptions& options) {
    ModelTracker tracker(dir / file, KinectCamera(), options);
    tracker.InitFromPose(frame, truth);
    EXPECT_GE(tracker.ProjectedModel(truth).size(), 6u) << file;  // Door, wall, floor line, corner.
    const TrackResult result = tracker.Track(frame, truth);
    EXPECT_TRUE(result.valid()) << file << ": " << ToString(result.status) << ": " << result.reason;
    return (result.tracked_T_M_C.translation() - truth.translation()).norm();
  };
  const double wireframe = error_m("wireframe.cao", {});
  EXPECT_LT(wireframe, 0.03);
  for (const char* file : {"converted.cao", "converted.wrl"})
    EXPECT_LT(error_m(file, {}), wireframe + 0.005) << file;
  ModelTrackerOptions open_gate;
  open_gate.max_jump_m = 0.2;
  EXPECT_GT(error_m("exact.cao", open_gate), 0.05);
}

TEST(ModelTrackerTest, TracksVispsCastleSequence) {
  VispCastleSequence sequence(VispImagesRoot() + "/mbt-depth/Castle-simu");
  const std::vector<StampedPose> truth = sequence.groundtruth();
  ModelTrackerOptions edges_alone;  // ViSP's edges, as the probe below describes them.
  edges_alone.dense_depth_model_size_m = 0.0;
  ModelTracker tracker(VispImagesRoot() + "/mbt-depth/Castle-simu/Models/chateau.cao",
                       sequence.camera(),
                       edges_alone);
  ASSERT_FALSE(tracker.uses_depth());
  int valid = 0;
  std::vector<double> rotation_errors_deg;
  for (size_t i = 0; i < truth.size(); ++i) {
    const FrameResult frame = sequence.Next();
    ASSERT_EQ(frame.status, FrameStatus::kFrame);
    if (i == 0)
      tracker.InitFromPose(frame.frame, truth[0].T_M_C);
    const TrackResult result = tracker.Track(frame.frame, truth[i].T_M_C);
    if (!result.valid())
      continue;
    ++valid;
    EXPECT_LT((result.pose->T_M_C.translation() - truth[i].T_M_C.translation()).norm(), 0.03) << i;
    rotation_errors_deg.push_back(
        result.pose->T_M_C.rotation().angularDistance(truth[i].T_M_C.rotation()) * 180.0 / M_PI);
  }
  EXPECT_GE(valid, 25);
  // What ViSP 3.5 does on this sequence, kept as a probe: started from the exact pose every frame,
  // it ends a quarter of a degree off (measured median 0.30 deg), a bias of the model against the
  // images that no per-frame information shows; the covariance floor of a Castle-simu run must
  // cover it (benchmarks/README.md).
  std::nth_element(rotation_errors_deg.begin(),
                   rotation_errors_deg.begin() + rotation_errors_deg.size() / 2,
                   rotation_errors_deg.end());
  const double median = rotation_errors_deg[rotation_errors_deg.size() / 2];
  EXPECT_GT(median, 0.15);
  EXPECT_LT(median, 0.6);
}

// An object's model gets ViSP's dense depth without being asked (dense_depth_model_size_m), a
// building's does not, and a recording without depth turns it off at the first frame. On
// Castle-simu, from the exact pose every frame, the depth makes the castle's pose more accurate
// than its edges alone (measured median 1.8 mm against 2.4 mm; in the pipeline, where the start is
// the fuser's prediction, the run's ATE goes from 5.7 to 2.0 mm: benchmarks/README.md).
TEST(ModelTrackerTest, AnObjectsModelIsTrackedWithDenseDepth) {
  const std::string castle = VispImagesRoot() + "/mbt-depth/Castle-simu";
  auto median_error_m = [&](const ModelTrackerOptions& options, bool* used_depth) {
    VispCastleSequence sequence(castle);
    const std::vector<StampedPose> truth = sequence.groundtruth();
    ModelTracker tracker(castle + "/Models/chateau.cao", sequence.camera(), options);
    std::vector<double> errors;
    for (size_t i = 0; i < truth.size(); ++i) {
      const FrameResult frame = sequence.Next();
      if (i == 0)
        tracker.InitFromPose(frame.frame, truth[0].T_M_C);
      const TrackResult result = tracker.Track(frame.frame, truth[i].T_M_C);
      if (result.valid())
        errors.push_back((result.pose->T_M_C.translation() - truth[i].T_M_C.translation()).norm());
    }
    *used_depth = tracker.uses_depth();
    EXPECT_GE(errors.size(), 30u);
    return Percentile(errors, 50);
  };
  bool used_depth = false;
  ModelTrackerOptions edges_alone;
  edges_alone.dense_depth_model_size_m = 0.0;
  const double edges_m = median_error_m(edges_alone, &used_depth);
  EXPECT_FALSE(used_depth);
  const double with_depth_m = median_error_m({}, &used_depth);
  EXPECT_TRUE(used_depth);
  RecordProperty("edges_median_m", std::to_string(edges_m));
  RecordProperty("depth_median_m", std::to_string(with_depth_m));
  EXPECT_LT(with_depth_m, 0.85 * edges_m);
  EXPECT_LT(with_depth_m, 0.0022);

  // A frame without depth (a grey recording) at the start: edges alone from then on.
  VispCastleSequence sequence(castle);
  RgbdFrame grey = sequence.Next().frame;
  grey.depth_m = cv::Mat::zeros(grey.bgr.size(), CV_32FC1);
  ModelTracker object(castle + "/Models/chateau.cao", sequence.camera());
  EXPECT_TRUE(object.uses_depth());
  object.InitFromPose(grey, sequence.groundtruth()[0].T_M_C);
  EXPECT_FALSE(object.uses_depth());
  EXPECT_TRUE(object.Track(grey, sequence.groundtruth()[0].T_M_C).valid());

  // A building's model (the synthetic corridors, 20 m across): edges alone.
  TempDir dir;
  WriteCao(dir / "building.cao", MakeBuilding().wireframe);
  EXPECT_FALSE(ModelTracker(dir / "building.cao", KinectCamera()).uses_depth());
}

// std::cout belongs to the whole process: loading a model must not point it elsewhere, or what
// another thread writes meanwhile is lost. ViSP's own lines ("> 4 points", whatever its verbose
// flag) show where std::cout pointed while the model loaded: they must reach the caller's buffer.
// A model that cannot load leaves std::cout where it was too.
TEST(ModelTrackerTest, LoadingAModelLeavesStdCoutWhereTheCallerPointedIt) {
  const testing::TempDir dir;
  testing::WriteText(dir / "square.cao", "V1\n4\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n0\n0\n1\n4 0 1 2 3\n");
  testing::WriteText(dir / "huge.cao", "V1\n999999999999\n0 0 0\n");
  testing::WriteText(dir / "broken.wrl", "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet {\n");
  std::ostringstream callers_buffer;
  std::streambuf* const before = std::cout.rdbuf(callers_buffer.rdbuf());
  std::string loaded;
  try {
    ModelTracker tracker(dir / "square.cao", KinectCamera());
    loaded = callers_buffer.str();
    for (const char* file : {"huge.cao", "missing.cao", "broken.wrl", "missing.wrl"}) {
      SCOPED_TRACE(file);
      MBFUSE_EXPECT_THROW_WITH(ModelTracker(dir / file, KinectCamera()), std::runtime_error, file);
      EXPECT_EQ(std::cout.rdbuf(), callers_buffer.rdbuf());
    }
  } catch (...) {
    std::cout.rdbuf(before);
    throw;
  }
  std::cout.rdbuf(before);
  EXPECT_NE(loaded.find("> 4 points"), std::string::npos) << "std::cout got: '" << loaded << "'";
}

// ViSP reads a .wrl through Coin, whose scene database is one per process and not thread-safe,
// and each tracker that read one tears that database down when it is destroyed. Trackers made
// and destroyed on several threads at once (two estimators in one navigation stack) crashed the
// process without a lock around Coin's use.
TEST(ModelTrackerTest, VrmlModelsLoadOnSeveralThreadsAtOnce) {
  const testing::TempDir dir;
  WriteWrl(dir / "building.wrl", MakeBuilding().wireframe);
  std::atomic<int> made{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 5; ++i) {
        const ModelTracker tracker(dir / "building.wrl", KinectCamera());
        if (!tracker.initialized() && !tracker.uses_depth())  // A building: edges, no pose yet.
          made.fetch_add(1);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(made.load(), 20);
}

// Found by the fuzz harness visp_model: ViSP 3.5 dereferenced Coin's null scene for any .wrl that
// Coin cannot parse, and the process died (a segfault, whatever the caller caught).
TEST(ModelTrackerTest, AWrlThatCoinCannotParseIsRefusedNotCrashedOn) {
  const testing::TempDir dir;
  testing::WriteText(dir / "not_vrml.wrl", "V1\n3\n0 0 0\n1 0 0\n0 1 0\n0\n0\n1\n3 0 1 2\n");
  MBFUSE_EXPECT_THROW_WITH(ModelTracker(dir / "not_vrml.wrl", KinectCamera()),
                           std::runtime_error,
                           "not_vrml.wrl",
                           "Coin");
}

// Every option out of range is refused with its name, before ViSP sees it.
TEST(ModelTrackerTest, OptionsOutOfRangeAreRefusedByName) {
  std::string why;
  EXPECT_TRUE(ModelTrackerOptions().IsValid(&why)) << why;
  const std::vector<std::pair<std::string, std::function<void(ModelTrackerOptions*)>>> cases = {
      {"me_range_px", [](ModelTrackerOptions* o) { o->me_range_px = 0; }},
      {"me_mu1", [](ModelTrackerOptions* o) { o->me_mu1 = 1.5; }},
      {"far_clip_m", [](ModelTrackerOptions* o) { o->far_clip_m = o->near_clip_m; }},
      {"angle_disappear_deg", [](ModelTrackerOptions* o) { o->angle_disappear_deg = 10.0; }},
      {"max_jump_m", [](ModelTrackerOptions* o) { o->max_jump_m = std::nan(""); }},
      {"site_correlation", [](ModelTrackerOptions* o) { o->site_correlation = 1.0; }},
      {"sigma_rotation_floor_rad",
       [](ModelTrackerOptions* o) { o->sigma_rotation_floor_rad = -1; }},
      {"information_inflation", [](ModelTrackerOptions* o) { o->information_inflation = 0.0; }},
  };
  for (const auto& [field, spoil] : cases) {
    ModelTrackerOptions options;
    spoil(&options);
    EXPECT_FALSE(options.IsValid(&why)) << field;
    EXPECT_EQ(why.rfind(field, 0), 0u) << why;
    EXPECT_THROW(ModelTracker(VispImagesRoot() + "/mbt-depth/Castle-simu/Models/chateau.cao",
                              KinectCamera(),
                              options),
                 std::invalid_argument)
        << field;
  }
}

}  // namespace
}  // namespace mbfuse
