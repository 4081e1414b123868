// SPDX-License-Identifier: BSD-3-Clause
#include "viewer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "mbfuse/common/atomic_file.h"
#include "mbfuse/geometry/triangle_mesh.h"

namespace mbfuse {
namespace {

// Where the page's template and three.js live: the source tree this binary was built from.
constexpr const char* kAssetsDir = MBFUSE_VIEWER_ASSETS_DIR;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error(path + ": cannot read (viewer asset)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Millimetres are plenty for drawing, and keep the page small.
double Rounded(double value, double unit = 1e-3) { return std::round(value / unit) * unit; }

void AppendPoint(const Eigen::Vector3d& p, nlohmann::json* flat) {
  for (int i = 0; i < 3; ++i) {
    flat->push_back(Rounded(p[i]));
  }
}

nlohmann::json Trajectories(const std::vector<ViewerTrajectory>& trajectories) {
  std::map<int64_t, Eigen::Vector3d> truth;
  for (const ViewerTrajectory& trajectory : trajectories) {
    if (trajectory.name == "ground truth") {
      for (const StampedPose& pose : trajectory.poses) {
        truth[pose.t_ns] = pose.T_M_C.translation();
      }
    }
  }
  nlohmann::json list = nlohmann::json::array();
  for (const ViewerTrajectory& trajectory : trajectories) {
    nlohmann::json t = {{"name", trajectory.name},
                        {"t", nlohmann::json::array()},
                        {"p", nlohmann::json::array()},
                        {"q", nlohmann::json::array()},
                        {"error", nlohmann::json::array()},
                        {"valid", nlohmann::json::array()}};
    const bool is_truth = trajectory.name == "ground truth";
    for (const StampedPose& pose : trajectory.poses) {
      t["t"].push_back(Rounded(pose.t_ns * 1e-9, 1e-6));
      AppendPoint(pose.T_M_C.translation(), &t["p"]);
      const Eigen::Quaterniond& q = pose.T_M_C.rotation();
      for (const double c : {q.x(), q.y(), q.z(), q.w()}) {
        t["q"].push_back(Rounded(c, 1e-5));
      }
      const auto gt = truth.find(pose.t_ns);
      t["error"].push_back(
          gt == truth.end() || is_truth
              ? nlohmann::json(nullptr)
              : nlohmann::json(Rounded((pose.T_M_C.translation() - gt->second).norm())));
      t["valid"].push_back(!is_truth && std::binary_search(trajectory.tracker_valid_ns.begin(),
                                                           trajectory.tracker_valid_ns.end(),
                                                           pose.t_ns)
                               ? 1
                               : 0);
    }
    list.push_back(std::move(t));
  }
  return list;
}

nlohmann::json Cloud(const std::string& path, int max_points) {
  nlohmann::json cloud = {{"points", nlohmann::json::array()}, {"colors", nlohmann::json::array()}};
  if (path.empty()) {
    return cloud;
  }
  const PointCloud points = ReadPointCloudPly(path);
  const std::size_t stride =
      std::max<std::size_t>(1, (points.points.size() + max_points - 1) / max_points);
  for (std::size_t i = 0; i < points.points.size(); i += stride) {
    AppendPoint(points.points[i], &cloud["points"]);
    if (!points.colors.empty()) {
      for (const uint8_t c : points.colors[i]) {
        cloud["colors"].push_back(c);
      }
    }
  }
  return cloud;
}

nlohmann::json Mesh(const TriangleMesh& triangles, int max_triangles) {
  nlohmann::json mesh = {{"vertices", nlohmann::json::array()},
                         {"triangles", nlohmann::json::array()}};
  if (static_cast<int>(triangles.triangles.size()) > max_triangles) {
    return mesh;  // A dense scan would not draw smoothly; the wireframe stands for it.
  }
  for (const Eigen::Vector3d& v : triangles.vertices) {
    AppendPoint(v, &mesh["vertices"]);
  }
  for (const auto& triangle : triangles.triangles) {
    for (const int index : triangle) {
      mesh["triangles"].push_back(index);
    }
  }
  return mesh;
}

nlohmann::json ModelEdges(const std::vector<std::array<Eigen::Vector3d, 2>>& segments) {
  nlohmann::json edges = nlohmann::json::array();
  for (const auto& [a, b] : segments) {
    AppendPoint(a, &edges);
    AppendPoint(b, &edges);
  }
  return edges;
}

}  // namespace

ViewedModel ReadViewedModel(const std::string& model_path) {
  ViewedModel viewed;
  if (!IsImportableModel(model_path)) {
    viewed.model = ReadPolygonModel(model_path);
    return viewed;
  }
  ImportedBuilding building = ImportBuilding(model_path);
  viewed.model = std::move(building.model);
  viewed.storeys = std::move(building.storeys);
  viewed.mesh = std::move(building.mesh);
  return viewed;
}

TriangleMesh ViewerBuildingMesh(const std::string& sequence, const ViewedModel& model) {
  const std::string own = sequence + "/model/building.ply";
  return std::filesystem::is_regular_file(own) ? ReadMesh(own) : model.mesh;
}

void WriteViewer(const ViewerData& data, const std::string& dir, const ViewerLimits& limits) {
  nlohmann::json page;
  page["title"] = data.title;
  page["model_edges"] = ModelEdges(data.model_edges);
  page["mesh"] = Mesh(data.mesh, limits.max_mesh_triangles);
  page["cloud"] = Cloud(data.cloud_path, limits.max_cloud_points);
  page["trajectories"] = Trajectories(data.trajectories);
  page["overlays"] = nlohmann::json::array();
  for (const auto& [t_ns, src] : data.overlays) {
    page["overlays"].push_back({{"t", Rounded(t_ns * 1e-9, 1e-6)}, {"src", src}});
  }
  page["results_markdown"] = data.results_markdown;
  page["camera"] = {{"fx", data.camera.fx},
                    {"fy", data.camera.fy},
                    {"width", data.camera.width},
                    {"height", data.camera.height}};
  // The data goes inline (a page opened from disk may not fetch files); "</" would end the script.
  std::string json = page.dump();
  for (std::size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at + 2)) {
    json.replace(at, 2, "<\\/");
  }
  std::string html = ReadFile(std::string(kAssetsDir) + "/tools/viewer/viewer.html");
  const std::string marker = "/*MBFUSE_DATA*/null";
  const std::size_t at = html.find(marker);
  if (at == std::string::npos) {
    throw std::runtime_error("viewer.html: no data marker");
  }
  html.replace(at, marker.size(), json);
  std::filesystem::create_directories(dir);
  // The library first, then the page that loads it, each whole: a run stopped meanwhile leaves no
  // page that shows half a run.
  WriteFileAtomically(dir + "/three.min.js",
                      ReadFile(std::string(kAssetsDir) + "/third_party/three/three.min.js"));
  WriteFileAtomically(dir + "/index.html", html);
}

}  // namespace mbfuse
