// SPDX-License-Identifier: BSD-3-Clause
// The results viewer: one static page (viewer/index.html, three.js beside it) that shows a run in
// 3D from disk, with no server: the building, the trajectories, the map and the overlays.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mbfuse/evaluation/trajectory_metrics.h"
#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/geometry/triangle_mesh.h"
#include "mbfuse/model/polygon_model.h"
#include "mbfuse/model_import/import_building.h"

namespace mbfuse {

struct ViewerTrajectory {
  std::string name;  ///< "ground truth" or a mode.
  std::vector<StampedPose> poses;
  /// Stamps at which the model tracker gave a valid pose (the colouring by validity); empty for
  /// the ground truth.
  std::vector<int64_t> tracker_valid_ns;
};

struct ViewerData {
  std::string title;
  /// The wireframe's edges in M (PolygonModel::EdgeSegments), drawn as lines; may be empty.
  std::vector<std::array<Eigen::Vector3d, 2>> model_edges;
  TriangleMesh mesh;       ///< The building's surfaces, drawn translucent; may be empty.
  std::string cloud_path;  ///< A map (PLY point cloud); optional.
  std::vector<ViewerTrajectory> trajectories;
  /// Overlay images (paths relative to the viewer's folder) and their stamps.
  std::vector<std::pair<int64_t, std::string>> overlays;
  /// A Markdown table of the run's numbers (results.md), shown in the side panel.
  std::string results_markdown;
  PinholeCamera camera;  ///< The shape of the frustum.
};

/// Limits that keep the page light enough for a browser to draw smoothly.
struct ViewerLimits {
  int max_cloud_points = 150'000;
  int max_mesh_triangles = 50'000;
};

/// A run's model file as the plots and the viewer draw it, read once.
struct ViewedModel {
  PolygonModel model;
  std::vector<Storey> storeys;  ///< An IFC building's.
  TriangleMesh mesh;            ///< A building's or a mesh file's surfaces; empty for a .cao.
};
/// Reads any file ReadPolygonModel reads: what ImportBuilding reads gives all three, a .cao its
/// polygons. Throws as those do (a .wrl is not read).
ViewedModel ReadViewedModel(const std::string& model_path);

/// The building's surfaces for the viewer: the sequence's own mesh (<sequence>/model/building.ply,
/// what its camera saw) when it has one, else the model file's (IFC, glTF, OBJ, PLY: a real
/// recording tracked against the user's building); empty when there is neither.
TriangleMesh ViewerBuildingMesh(const std::string& sequence, const ViewedModel& model);

/// Writes <dir>/index.html and <dir>/three.min.js. Errors are attached to each pose by stamp
/// against the trajectory named "ground truth", if there is one. Throws std::runtime_error naming
/// the file when an input or the page's assets cannot be read, or the page cannot be written.
void WriteViewer(const ViewerData& data, const std::string& dir, const ViewerLimits& limits = {});

}  // namespace mbfuse
