# Polygon (wireframe) models, their ViSP files (.cao, .wrl, .init, clicks), TIN -> polygon, and
# the model's faces as one ray-cast index (ModelSurface: the depth check's, the depth alignment's,
# the localizer's).
mbfuse_add_library(model src/polygon_model.cc src/cao_load.cc src/model_projection.cc src/tin_to_polygon.cc src/t_junctions.cc
  src/model_surface.cc src/model_section.cc src/model_parts.cc)
target_link_libraries(mbfuse_model PUBLIC Eigen3::Eigen mbfuse::geometry mbfuse::factors)
