# The loop of docs/architecture.md's data flow: frames -> odometry + model tracker -> fuser ->
# estimates, and running it over a sequence with a report.
mbfuse_add_library(pipeline src/pipeline.cc src/run.cc src/config.cc)
target_link_libraries(mbfuse_pipeline PUBLIC mbfuse::odometry mbfuse::model_tracker mbfuse::estimator
  mbfuse::evaluation nlohmann_json::nlohmann_json PRIVATE mbfuse::model opencv_core)
