// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_c2m_bench: cloud-to-mesh throughput against a 10,000-triangle mesh (a bumpy 2 x 1 m
// surface, 100 x 50 cells), for 1 M points scattered within 0.5 m of it.
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "mbfuse/common/stopwatch.h"
#include "mbfuse/mapping/cloud_to_mesh.h"

int main() {
  mbfuse::TriangleMesh mesh;
  const int nx = 100, ny = 50;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const double x = 2.0 * i / nx, y = 1.0 * j / ny;
      mesh.vertices.emplace_back(x, y, 0.05 * std::sin(9 * x) * std::cos(7 * y));
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      mesh.triangles.push_back({a, b, d});
      mesh.triangles.push_back({a, d, c});
    }
  }
  const mbfuse::TriangleIndex index(mesh);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> ux(-0.2, 2.2), uy(-0.2, 1.2), uz(-0.5, 0.5);
  std::normal_distribution<double> near(0.0, 0.02);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // "uniform": every point anywhere within 0.5 m of the surface (a harsh case); "map-like": 90 %
  // within a few centimetres (sigma 2 cm), 10 % uniform, as a registered map is.
  for (const char* distribution : {"uniform", "map-like"}) {
    std::vector<Eigen::Vector3d> points(1'000'000);
    for (auto& p : points) {
      p = Eigen::Vector3d(ux(rng), uy(rng), uz(rng));
      if (std::string(distribution) == "map-like" && unit(rng) < 0.9) {
        p.z() = 0.05 * std::sin(9 * p.x()) * std::cos(7 * p.y()) + near(rng);
      }
    }
    std::printf(
        "%s: %zu triangles, %zu points\n", distribution, mesh.triangles.size(), points.size());
    for (int threads : {1, 2}) {
      const mbfuse::Stopwatch timer;
      const mbfuse::C2MResult result =
          mbfuse::CloudToMesh(points, index, false, {0.1, 0.2, 0.5, 1.0}, threads);
      const double s = timer.ElapsedS();
      std::printf("threads %d: %.3f s, %.2f M points/s (within 0.1 m: %.3f)\n",
                  threads,
                  s,
                  points.size() / s * 1e-6,
                  result.thresholds[0].fraction);
    }
  }
  return 0;
}
