# Polygon (wireframe) models, their ViSP files (.cao, .wrl, .init, clicks) and TIN -> polygon.
mbfuse_add_library(model src/polygon_model.cc src/model_projection.cc src/tin_to_polygon.cc)
target_link_libraries(mbfuse_model PUBLIC Eigen3::Eigen mbfuse::geometry mbfuse::factors)
