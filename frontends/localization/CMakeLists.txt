# Finding the camera in the building without a click or a prior (automatic initialisation and
# relocalisation): candidates from the depth's planes, scored by the depth and the edges.
mbfuse_add_library(localization src/scene_planes.cc src/pose_candidates.cc src/edge_fit.cc
  src/localizer.cc src/localizer_search.cc)
target_link_libraries(mbfuse_localization PUBLIC mbfuse::depth_model mbfuse::model mbfuse::io
  PRIVATE mbfuse::common mbfuse::estimator opencv_imgproc)
