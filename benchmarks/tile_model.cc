// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_tile_model: a building of N copies of a model per storey and M storeys, for the scale
// measurements (benchmarks/README.md, "A bigger building"). The original stays where it is, so a
// sequence recorded in it walks the first copy of the lowest storey; the other copies sit beside
// it on a grid, a gap apart, and every storey repeats the first one storey_height higher.
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "mbfuse/model/polygon_model.h"

int main(int argc, char** argv) try {
  std::string in, out;
  int rooms = 1, storeys = 1;
  double gap_m = 1.0, storey_height_m = 0.0;
  CLI::App app{"Tile a .cao model into a bigger building: copies beside it and storeys above."};
  app.add_option("--in", in, "The model (.cao)")->required();
  app.add_option("--out", out, "The tiled model (.cao)")->required();
  app.add_option("--rooms", rooms, "Copies per storey, the original included")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  app.add_option("--storeys", storeys, "Storeys, the original's the lowest")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--gap", gap_m, "Metres between copies")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--storey-height",
                 storey_height_m,
                 "Metres from storey to storey (0: the model's height plus 0.3 m of slab)")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);

  const mbfuse::PolygonModel original = mbfuse::ReadCao(in);
  const mbfuse::PolygonModel building =
      mbfuse::TiledModel(original, rooms, storeys, gap_m, storey_height_m);
  mbfuse::WriteCao(out, building);
  std::printf("%s: %d rooms x %d storeys of %s (%zu faces each): %zu faces, %zu points\n",
              out.c_str(),
              rooms,
              storeys,
              in.c_str(),
              original.faces.size(),
              building.faces.size(),
              building.points.size());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "mbfuse_tile_model: %s\n", e.what());
  return 1;
}
