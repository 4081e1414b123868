# The pieces every frontend shares, once: camera model, triangle mesh with PLY/OBJ I/O, and one
# spatial index over triangles for ray casts and closest points.
mbfuse_add_library(geometry src/pinhole_camera.cc src/triangle_mesh.cc src/mesh_io.cc
  src/triangle_index.cc src/yaml_file.cc)
target_link_libraries(mbfuse_geometry PUBLIC Eigen3::Eigen opencv_core yaml-cpp PRIVATE embree)
