# ViSP's model-based tracker behind our types (no ViSP type in the public header).
find_package(VISP 3.5 REQUIRED COMPONENTS visp_core visp_mbt)
# Coin reads .wrl models for ViSP; we read them once first (src/vrml_check.h says why).
find_package(Coin 4 REQUIRED)
mbfuse_add_library(model_tracker src/model_tracker.cc src/model_tracker_options.cc src/model_edges.cc
  src/pose_from_points.cc src/depth_gates.cc src/vrml_check.cc src/visp_pose.cc src/model_file.cc src/hidden_sites.cc
  src/visp_setup.cc)
target_link_libraries(mbfuse_model_tracker PUBLIC mbfuse::io mbfuse::estimator mbfuse::depth_model mbfuse::model
  PRIVATE mbfuse::model_import visp_core visp_mbt Coin::Coin opencv_imgproc opencv_calib3d)
