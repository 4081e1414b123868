# The loop of docs/architecture.md's data flow, one frame at a time: frames -> odometry + model
# tracker -> fuser -> estimates. It knows frames, not files, reports or evaluation (runner/ does).
mbfuse_add_library(pipeline src/pipeline.cc src/motion_prior.cc src/pipeline_localization.cc
  src/odometry_ahead.cc)
target_link_libraries(mbfuse_pipeline PUBLIC mbfuse::odometry mbfuse::model_tracker mbfuse::localization mbfuse::estimator
  mbfuse::common PRIVATE mbfuse::model opencv_core)
