# Synthetic building, renderer, camera paths and the sequence generator behind mbfuse_gen.
set(MBFUSE_COMPONENT frontends)  # The package component (cmake/mbfuseConfig.cmake.in).
mbfuse_add_library(sim src/building.cc src/texture.cc src/renderer.cc src/scenario.cc
  src/sequence_generator.cc src/walkthrough.cc src/floor_plan.cc src/world_changes.cc
  src/people.cc)
target_link_libraries(mbfuse_sim PUBLIC mbfuse::geometry mbfuse::model mbfuse::model_import mbfuse::factors opencv_core
  PRIVATE mbfuse::io nlohmann_json::nlohmann_json opencv_calib3d)
