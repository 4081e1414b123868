# Map in the model frame (voxel-averaged coloured cloud) and cloud-to-mesh accuracy (C2M).
mbfuse_add_library(mapping src/point_map.cc src/cloud_to_mesh.cc)
target_link_libraries(mbfuse_mapping PUBLIC mbfuse::io mbfuse::geometry mbfuse::factors)
