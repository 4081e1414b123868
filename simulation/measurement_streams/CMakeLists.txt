# The measurement-stream simulator (no images): for the estimator's tests and mbfuse_sim_bench.
# Not installed and not exported: users simulate with their own sensors, not ours.
add_library(mbfuse_measurement_streams STATIC src/measurement_streams.cc)
add_library(mbfuse::measurement_streams ALIAS mbfuse_measurement_streams)
target_include_directories(mbfuse_measurement_streams PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mbfuse_measurement_streams PUBLIC mbfuse::estimator mbfuse::common)
mbfuse_set_warnings(mbfuse_measurement_streams)
