set(MBFUSE_COMPONENT evaluation)  # The package component (cmake/mbfuseConfig.cmake.in).
# Estimates against ground truth: association, alignment, ATE / RPE / NEES.
mbfuse_add_library(evaluation src/trajectory_metrics.cc src/association.cc src/alignment.cc)
target_link_libraries(mbfuse_evaluation PUBLIC mbfuse::common)
