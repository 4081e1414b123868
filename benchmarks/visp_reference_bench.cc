// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_visp_reference_bench: ViSP's own vpMbGenericTracker on a ViSP RGB-D recording (the layout
// of mbt-depth/castel), set up as ViSP's own example sets it up: edges in the colour camera, dense
// depth in the depth camera, both from the recording's XML files, the depth camera placed by
// depth_M_color.txt, the point cloud in the depth camera's own frame (not registered to the
// colour), started from <model>.0.pos. It writes the colour camera's trajectory in the model
// frame (TUM), the reference mbfuse_run's trajectory on the same frames is compared with.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core/mat.hpp>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImageConvert.h>
#include <visp3/core/vpQuaternionVector.h>
#include <visp3/io/vpImageIo.h>
#include <visp3/mbt/vpMbGenericTracker.h>

#include "mbfuse/common/statistics.h"
#include "mbfuse/common/stopwatch.h"
#include "mbfuse/common/tum_trajectory.h"
#include "mbfuse/io/visp_castle_sequence.h"
#include "mbfuse/io/visp_rgbd_sequence.h"

namespace {
namespace fs = std::filesystem;

struct Args {
  std::string sequence;
  std::string out = "visp_reference.txt";
  std::vector<double> depth_distortion;  // librealsense's inverse Brown-Conrady k1 k2 p1 p2 k3
  bool edges_only = false;
  double rate_hz = 30.0;
};

/// The depth image as a point cloud in the depth camera's own frame, each pixel lifted as the
/// reader lifts it (librealsense's deprojection when `lift` is not a pinhole).
std::vector<vpColVector> PointCloud(const cv::Mat& depth_m,
                                    const mbfuse::PinholeCamera& camera,
                                    const mbfuse::InverseBrownConrady& lift) {
  std::vector<vpColVector> cloud(static_cast<size_t>(depth_m.rows) * depth_m.cols);
  for (int v = 0; v < depth_m.rows; ++v) {
    for (int u = 0; u < depth_m.cols; ++u) {
      const Eigen::Vector3d p = depth_m.at<float>(v, u) * lift.Ray(camera, u, v);
      vpColVector& point = cloud[static_cast<size_t>(v) * depth_m.cols + u];
      point.resize(3);
      point[0] = p.x();
      point[1] = p.y();
      point[2] = p.z();
    }
  }
  return cloud;
}

mbfuse::StampedPose ModelFromColour(int64_t t_ns, const vpHomogeneousMatrix& cMo) {
  const vpHomogeneousMatrix oMc = cMo.inverse();
  const vpQuaternionVector q(oMc.getRotationMatrix());
  const vpTranslationVector t = oMc.getTranslationVector();
  mbfuse::StampedPose pose;
  pose.t_ns = t_ns;
  pose.T_M_C = mbfuse::Pose3(Eigen::Vector3d(t[0], t[1], t[2]),
                             Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized());
  return pose;
}

int Run(const Args& a) {
  const mbfuse::VispRgbdSequence recording(a.sequence);  // Finds the files; its frames unused.
  const fs::path root(a.sequence);
  const fs::path model = mbfuse::VispRgbdSequence::ModelOf(a.sequence);
  const fs::path colour_xml = fs::path(model).replace_extension(".xml");
  const fs::path depth_xml = fs::path(model).replace_filename(model.stem().string() + "_depth.xml");
  if (!fs::exists(depth_xml))
    throw std::runtime_error(depth_xml.string() + ": no such file (the depth camera's XML)");
  const mbfuse::PinholeCamera& depth_camera = recording.depth_camera();
  mbfuse::InverseBrownConrady lift = recording.depth_lift();  // Its depth_distortion.txt, if any.
  if (!a.depth_distortion.empty())
    std::copy(a.depth_distortion.begin(), a.depth_distortion.end(), lift.k.begin());
  vpImage<unsigned char> I;
  vpImageIo::read(I, mbfuse::NumberedPath(recording.image_pattern(), 0));

  std::vector<int> types = {vpMbGenericTracker::EDGE_TRACKER};
  if (!a.edges_only)
    types.push_back(vpMbGenericTracker::DEPTH_DENSE_TRACKER);
  vpMbGenericTracker tracker(types);
  if (a.edges_only) {
    tracker.loadConfigFile(colour_xml.string());
    tracker.loadModel(model.string());
  } else {
    tracker.loadConfigFile(colour_xml.string(), depth_xml.string());
    tracker.loadModel(model.string(), model.string());
    vpHomogeneousMatrix depth_M_color;
    std::ifstream file((root / "depth_M_color.txt").string());
    depth_M_color.load(file);
    tracker.setCameraTransformationMatrix({{"Camera2", depth_M_color}});
  }
  // ViSP reads its own .0.pos (the first frame's cMo as a pose vector).
  tracker.initFromPose(I, fs::path(model).replace_extension(".0.pos").string());

  std::vector<mbfuse::StampedPose> poses;
  std::vector<double> track_ms;
  for (int i = 0; i < recording.size(); ++i) {
    vpImageIo::read(I, mbfuse::NumberedPath(recording.image_pattern(), i));
    const std::vector<vpColVector> cloud =
        PointCloud(mbfuse::ReadVispDepthBin(mbfuse::NumberedPath(recording.depth_pattern(), i),
                                            recording.metres_per_unit()),
                   depth_camera,
                   lift);
    const mbfuse::Stopwatch clock;
    if (a.edges_only) {
      tracker.track(I);
    } else {
      std::map<std::string, const vpImage<unsigned char>*> images = {{"Camera1", &I}};
      std::map<std::string, const std::vector<vpColVector>*> clouds = {{"Camera2", &cloud}};
      std::map<std::string, unsigned> widths = {{"Camera2", depth_camera.width}};
      std::map<std::string, unsigned> heights = {{"Camera2", depth_camera.height}};
      tracker.track(images, clouds, widths, heights);
    }
    track_ms.push_back(clock.ElapsedS() * 1e3);
    // Stamped as VispRgbdSequence stamps the frames mbfuse_run reads.
    poses.push_back(ModelFromColour(static_cast<int64_t>(std::llround(i * 1e9 / a.rate_hz)),
                                    tracker.getPose()));
  }
  mbfuse::WriteTumTrajectory(a.out, poses);
  std::printf(
      "%d frames tracked by vpMbGenericTracker (%s) -> %s; track() median %.1f ms, "
      "max %.1f ms\n",
      recording.size(),
      a.edges_only ? "edges" : "edges + dense depth",
      a.out.c_str(),
      mbfuse::Percentile(track_ms, 50),
      mbfuse::Percentile(track_ms, 100));
  return 0;
}

}  // namespace

// A tracking exception of ViSP's, or a file it cannot read, ends the run with its reason.
int main(int argc, char** argv) try {
  Args a;
  CLI::App app{
      "ViSP's own vpMbGenericTracker (edges + dense depth, the recording's XML settings) "
      "on a ViSP RGB-D recording: the reference trajectory (TUM) for mbfuse_run."};
  app.add_option("--sequence", a.sequence, "ViSP RGB-D recording (e.g. mbt-depth/castel)")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--out", a.out, "Trajectory written (TUM, the colour camera in the model frame)");
  app.add_option("--depth-distortion",
                 a.depth_distortion,
                 "The depth camera's inverse Brown-Conrady k1 k2 p1 p2 k3 (librealsense's; "
                 "default the recording's depth_distortion.txt, else none)")
      ->expected(5);
  app.add_flag("--edges-only", a.edges_only, "Edges alone, no depth");
  app.add_option("--rate", a.rate_hz, "Frame rate the stamps are written at, Hz (mbfuse_run's)")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  return Run(a);
} catch (const vpException& e) {
  std::fprintf(stderr, "mbfuse_visp_reference_bench: ViSP: %s\n", e.getMessage());
  return 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "mbfuse_visp_reference_bench: %s\n", e.what());
  return 1;
}
