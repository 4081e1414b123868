// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_import_bench: building models into the tracker's model: the time to import each file
// (read, tessellate, polygons), what it holds, and the time ViSP's tracker then takes to load it
// (what a run pays before its first frame).
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mbfuse/common/statistics.h"
#include "mbfuse/common/stopwatch.h"
#include "mbfuse/model_import/import_building.h"
#include "mbfuse/model_tracker/model_tracker.h"

namespace {

struct Row {
  int elements = 0;
  size_t storeys = 0, triangles = 0, furniture = 0, faces = 0, edges = 0;
  std::vector<double> import_s, tracker_s;
};

Row Measure(const std::string& path, int repeats, const std::string& cao) {
  Row row;
  for (int r = 0; r < repeats; ++r) {
    const mbfuse::Stopwatch import_clock;
    const mbfuse::ImportedBuilding b = mbfuse::ImportBuilding(path);
    row.import_s.push_back(import_clock.ElapsedS());
    row.elements = 0;
    for (const auto& [what, count] : b.elements)
      row.elements += what.rfind("skipped", 0) ? count : 0;
    row.storeys = b.storeys.size();
    row.triangles = b.mesh.triangles.size();
    row.furniture = b.furniture.triangles.size();
    row.faces = b.model.faces.size();
    row.edges = b.model.Edges().size();
    mbfuse::WriteCao(cao, b.model);
    const mbfuse::Stopwatch tracker_clock;
    const mbfuse::ModelTracker tracker(cao, mbfuse::PinholeCamera{}, {});
    row.tracker_s.push_back(tracker_clock.ElapsedS());
  }
  return row;
}

}  // namespace

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  std::vector<std::string> files;
  int repeats = 3;
  CLI::App app{"Import building models (IFC, glTF, OBJ, PLY) and load them into ViSP's tracker."};
  app.add_option("files", files, "Building models (default: the four in tests/data/buildings)");
  app.add_option("--repeats", repeats, "Imports per file (medians are printed)")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  if (files.empty()) {
    for (const char* name :
         {"Duplex_A_20110907.ifc", "AC20-FZK-Haus.ifc", "LargeBuilding.ifc", "TallBuilding.ifc"})
      files.push_back(std::string(MBFUSE_SOURCE_DIR) + "/tests/data/buildings/" + name);
  }
  const std::string cao =
      (std::filesystem::temp_directory_path() / "mbfuse_import_bench.cao").string();
  std::printf(
      "| file | elements | storeys | triangles | furniture triangles | faces | edges | "
      "import s (median) | tracker load s (median) "
      "|\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  int failures = 0;
  for (const std::string& file : files) {
    try {
      const Row r = Measure(file, repeats, cao);
      std::printf("| %s | %d | %zu | %zu | %zu | %zu | %zu | %.2f | %.2f |\n",
                  std::filesystem::path(file).filename().c_str(),
                  r.elements,
                  r.storeys,
                  r.triangles,
                  r.furniture,
                  r.faces,
                  r.edges,
                  mbfuse::Percentile(r.import_s, 50),
                  mbfuse::Percentile(r.tracker_s, 50));
      std::fflush(stdout);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mbfuse_import_bench: %s\n", e.what());
      ++failures;
    }
  }
  std::filesystem::remove(cao);
  return failures == 0 ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
