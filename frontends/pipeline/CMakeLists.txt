# The loop of docs/architecture.md's data flow: frames -> odometry + model tracker -> fuser ->
# estimates, and running it over a sequence with a report.
mbfuse_add_library(pipeline src/pipeline.cc src/run.cc src/config.cc src/sequence_source.cc
  src/motion_prior.cc src/pipeline_localization.cc)
target_link_libraries(mbfuse_pipeline PUBLIC mbfuse::odometry mbfuse::model_tracker mbfuse::localization mbfuse::estimator
  mbfuse::common nlohmann_json::nlohmann_json PRIVATE mbfuse::evaluation mbfuse::model opencv_core)
if(MBFUSE_HAVE_OPENNI2)
  target_link_libraries(mbfuse_pipeline PRIVATE mbfuse::openni2)
  target_compile_definitions(mbfuse_pipeline PRIVATE MBFUSE_HAVE_OPENNI2)
endif()
