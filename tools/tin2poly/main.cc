// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_tin2poly: triangle mesh (TIN) to the polygon wireframe ViSP tracks (the paper's 2.3).
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "mbfuse/model/tin_to_polygon.h"

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  std::string in, out, wrl;
  mbfuse::TinToPolygonOptions options;
  options.flatten_relief_m = 0.15;  // A model for ViSP's edge tracker (see --help).
  CLI::App app{
      "Convert a triangle mesh (PLY/OBJ) into a polygon model (.cao, optionally .wrl) for ViSP."};
  app.add_option("--in", in, "Triangle mesh (PLY or OBJ)")->required();
  app.add_option("--out", out, "Polygon model (.cao)")->required();
  app.add_option("--wrl", wrl, "Also write VRML 2 (.wrl)");
  app.add_option(
      "--normal-tolerance-deg", options.normal_tolerance_deg, "Merge neighbours within this angle");
  app.add_option("--plane-tolerance-m",
                 options.plane_tolerance_m,
                 "...and this distance from the region's plane");
  app.add_option("--flatten-relief-m",
                 options.flatten_relief_m,
                 "Move reliefs shallower than this (door recesses) onto the surrounding face: an "
                 "edge tracker confuses their back edges with the front ones. 0: exact geometry")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    mbfuse::TinToPolygonReport report;
    const mbfuse::PolygonModel model = mbfuse::TinToPolygon(mbfuse::ReadMesh(in), options, &report);
    mbfuse::WriteCao(out, model);
    if (!wrl.empty())
      mbfuse::WriteWrl(wrl, model);
    std::printf(
        "%s: %d regions -> %zu faces, %zu points (%d holes as faces, %d reliefs flattened); "
        "repairs: %d welded vertices, %d degenerate triangles dropped, %d T-junction splits, %d "
        "flipped triangles, %d non-manifold edges\n",
        out.c_str(),
        report.regions,
        model.faces.size(),
        model.points.size(),
        report.holes,
        report.flattened_reliefs,
        report.welded_vertices,
        report.degenerate_triangles,
        report.t_junction_splits,
        report.flipped_triangles,
        report.non_manifold_edges);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_tin2poly: %s\n", e.what());
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
