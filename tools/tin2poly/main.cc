// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_tin2poly: a building model (a triangle mesh, a glTF scene or an IFC file) to the polygon
// wireframe ViSP tracks (the paper's 2.3), and the labelled mesh the renderer and the map use.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "mbfuse/common/stopwatch.h"
#include "mbfuse/model_import/import_building.h"

namespace {

void PrintReport(const std::string& out, const mbfuse::ImportedBuilding& b, double seconds) {
  const mbfuse::TinToPolygonReport& r = b.polygons;
  std::printf(
      "%s: %zu triangles -> %d regions -> %zu faces, %zu edges, %zu points (%d holes as faces, %d "
      "reliefs flattened, %d small faces dropped) in %.2f s; repairs: %d welded vertices, %d "
      "degenerate triangles "
      "dropped, %d T-junction splits, %d flipped triangles, %d non-manifold edges\n",
      out.c_str(),
      b.mesh.triangles.size(),
      r.regions,
      b.model.faces.size(),
      b.model.Edges().size(),
      b.model.points.size(),
      r.holes,
      r.flattened_reliefs,
      b.small_faces_dropped,
      seconds,
      r.welded_vertices,
      r.degenerate_triangles,
      r.t_junction_splits,
      r.flipped_triangles,
      r.non_manifold_edges);
  for (const auto& [what, count] : b.elements) {
    if (what != "mesh")
      std::printf("  %-28s %d\n", what.c_str(), count);
  }
  if (!b.furniture.triangles.empty())
    std::printf("  furniture: %zu triangles, not in the model\n", b.furniture.triangles.size());
  for (const mbfuse::Storey& s : b.storeys)
    std::printf("  storey %-22s at %.3f m\n", s.name.c_str(), s.elevation_m);
  if (b.geometry_errors > 0)
    std::printf("  %d elements without geometry; first: %s\n",
                b.geometry_errors,
                b.first_geometry_error.c_str());
}

}  // namespace

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  std::string in, out, wrl, mesh_out, furniture_out;
  mbfuse::ImportOptions options;
  mbfuse::TinToPolygonOptions& polygons = options.polygons;
  CLI::App app{
      "Convert a building model (IFC2X3 or IFC4 .ifc, glTF 2.0 .gltf/.glb, PLY or OBJ mesh) into "
      "a polygon model (.cao, optionally .wrl) for ViSP, and its surfaces into a triangle mesh."};
  app.add_option("--in", in, "Building model (.ifc, .gltf, .glb, .ply, .obj)")->required();
  app.add_option("--out", out, "Polygon model (.cao)")->required();
  app.add_option("--wrl", wrl, "Also write VRML 2 (.wrl)");
  app.add_option("--mesh",
                 mesh_out,
                 "Also write the building's surfaces as a labelled mesh (.ply or .obj): what "
                 "mbfuse_c2m and the renderer use");
  app.add_option("--furniture", furniture_out, "Also write an IFC file's furniture (.ply or .obj)");
  app.add_flag("--furniture-in-model",
               options.furniture_in_model,
               "Put the furniture in the polygon model too (it moves; off by default)");
  app.add_option("--min-face-area-m2",
                 options.min_face_area_m2,
                 "Leave faces smaller than this out of the polygon model (0: keep all)")
      ->capture_default_str();
  bool every_kind = false;
  app.add_flag("--every-element",
               every_kind,
               "Track every IFC element kind, windows, railings, members and plates too (by "
               "default they are in the mesh only)");
  std::string track;
  app.add_option("--track",
                 track,
                 "The element kinds in the polygon model, comma-separated, of wall, slab, roof, "
                 "door, window, stair, railing, column, beam, member, plate, covering (default "
                 "wall,slab,roof,door,column,beam,covering)")
      ->excludes("--every-element");
  app.add_option("--normal-tolerance-deg",
                 polygons.normal_tolerance_deg,
                 "Merge neighbours within this angle");
  app.add_option("--plane-tolerance-m",
                 polygons.plane_tolerance_m,
                 "...and this distance from the region's plane");
  app.add_option("--flatten-relief-m",
                 polygons.flatten_relief_m,
                 "Move reliefs shallower than this (door recesses) onto the surrounding face: an "
                 "edge tracker confuses their back edges with the front ones. 0: exact geometry")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (every_kind) {
    options.tracked_kinds.clear();
    for (int k = 0; k <= static_cast<int>(mbfuse::ElementKind::kOther); ++k) {
      if (k != static_cast<int>(mbfuse::ElementKind::kFurniture))
        options.tracked_kinds.push_back(static_cast<mbfuse::ElementKind>(k));
    }
  }
  try {
    if (!track.empty())
      options.tracked_kinds = mbfuse::ParseElementKinds(track);
    const mbfuse::Stopwatch clock;
    const mbfuse::ImportedBuilding building = mbfuse::ImportBuilding(in, options);
    const double seconds = clock.ElapsedS();
    for (const std::string& path : {out, wrl, mesh_out, furniture_out}) {
      const std::filesystem::path parent = std::filesystem::path(path).parent_path();
      if (!path.empty() && !parent.empty())
        std::filesystem::create_directories(parent);
    }
    mbfuse::WriteCao(out, building.model);
    if (!wrl.empty())
      mbfuse::WriteWrl(wrl, building.model);
    if (!mesh_out.empty())
      mbfuse::WriteMesh(mesh_out, building.mesh);
    if (!furniture_out.empty())
      mbfuse::WriteMesh(furniture_out, building.furniture);
    PrintReport(out, building, seconds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_tin2poly: %s\n", e.what());
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
