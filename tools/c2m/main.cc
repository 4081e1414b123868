// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_c2m: cloud-to-mesh distance statistics (the paper's Table 1; CloudCompare's C2M).
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mbfuse/common/stopwatch.h"
#include "mbfuse/geometry/triangle_index.h"
#include "mbfuse/mapping/cloud_to_mesh.h"
#include "mbfuse/model_import/import_building.h"

namespace {

// A histogram of |d| up to the largest threshold, as SVG bars.
void WriteHistogramSvg(const std::string& path,
                       const std::vector<double>& distances,
                       double max_d) {
  constexpr int kBins = 50;
  std::vector<int> bins(kBins, 0);
  int beyond = 0;
  for (double d : distances) {
    const double a = std::abs(d);
    if (!(a <= max_d)) {
      ++beyond;
      continue;
    }
    ++bins[std::min(kBins - 1, static_cast<int>(a / max_d * kBins))];
  }
  const int peak = std::max(1, *std::max_element(bins.begin(), bins.end()));
  std::ofstream out(path);
  out << "<svg xmlns='http://www.w3.org/2000/svg' width='700' height='360' "
         "font-family='sans-serif' "
         "font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n"
      << "<text x='350' y='20' text-anchor='middle' font-size='14'>cloud-to-mesh distance ("
      << distances.size() << " points, " << beyond << " beyond " << max_d << " m)</text>\n";
  for (int i = 0; i < kBins; ++i) {
    const double h = 260.0 * bins[i] / peak;
    out << "<rect x='" << 50 + i * 12 << "' y='" << 300 - h << "' width='11' height='" << h
        << "' fill='#1f77b4'/>\n";
  }
  for (int i = 0; i <= 5; ++i) {
    out << "<text x='" << 50 + i * 120 << "' y='318' text-anchor='middle'>" << max_d * i / 5
        << "</text>\n";
  }
  out << "<text x='350' y='345' text-anchor='middle'>|distance| [m]</text>\n</svg>\n";
}

}  // namespace

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  std::string cloud_path, mesh_path, json_path, histogram_path;
  bool signed_distance = false;
  int threads = 2;
  CLI::App app{
      "Cloud-to-mesh distances (closest point on the nearest triangle) and Table 1 statistics."};
  app.add_option("--cloud", cloud_path, "Point cloud (PLY)")->required();
  app.add_option("--mesh",
                 mesh_path,
                 "The building: a triangle mesh (PLY, OBJ, glTF) or an IFC file (its surfaces, no "
                 "furniture)")
      ->required();
  app.add_option(
      "--json", json_path, "Write points and thresholds as JSON (docs/executables.md's keys)");
  app.add_option("--histogram", histogram_path, "Write a histogram of the distances (SVG)");
  app.add_flag("--signed", signed_distance, "Sign distances by the nearest triangle's normal");
  app.add_option("--threads", threads, "Query threads")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    const mbfuse::PointCloud cloud = mbfuse::ReadPointCloudPly(cloud_path);
    const mbfuse::TriangleMesh mesh = mbfuse::ReadBuildingMesh(mesh_path);
    if (cloud.points.empty())
      throw std::runtime_error(cloud_path + ": no points");
    if (mesh.triangles.empty())
      throw std::runtime_error(mesh_path + ": no triangles");
    const mbfuse::TriangleIndex index(mesh);
    const mbfuse::Stopwatch timer;
    const mbfuse::C2MResult result =
        mbfuse::CloudToMesh(cloud.points, index, signed_distance, {0.1, 0.2, 0.5, 1.0}, threads);
    const double seconds = timer.ElapsedS();
    std::printf("%zu points against %zu triangles in %.3f s (%.2f M points/s)\n",
                result.points,
                mesh.triangles.size(),
                seconds,
                result.points / seconds * 1e-6);
    std::printf("| max distance [m] | fraction | mean [m] | std [m] |\n|---|---|---|---|\n");
    nlohmann::json thresholds = nlohmann::json::array();
    for (const mbfuse::C2MThreshold& t : result.thresholds) {
      std::printf(
          "| %.1f | %.4f | %.4f | %.4f |\n", t.max_distance_m, t.fraction, t.mean_m, t.std_m);
      thresholds.push_back({{"max_distance_m", t.max_distance_m},
                            {"fraction", t.fraction},
                            {"mean_m", t.mean_m},
                            {"std_m", t.std_m}});
    }
    if (!json_path.empty()) {
      std::ofstream(json_path) << nlohmann::json{{"points", result.points},
                                                 {"thresholds", thresholds},
                                                 {"signed", signed_distance},
                                                 {"seconds", seconds}}
                                      .dump(2)
                               << '\n';
    }
    if (!histogram_path.empty())
      WriteHistogramSvg(histogram_path, result.distances, 1.0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_c2m: %s\n", e.what());
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
