mbfuse_add_library(evaluation src/statistics.cc src/trajectory_metrics.cc src/tum_trajectory.cc)
target_link_libraries(mbfuse_evaluation PUBLIC mbfuse::factors)
