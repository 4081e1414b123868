# The depth image against the building model: a check of a model pose (does the model, seen from
# it, have the depth the sensor measured?) and an alignment of the depth to the model's planes.
mbfuse_add_library(depth_model src/depth_check.cc src/depth_alignment.cc)
target_link_libraries(mbfuse_depth_model PUBLIC mbfuse::geometry mbfuse::model mbfuse::io
  PRIVATE opencv_core)
