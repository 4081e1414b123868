mbfuse_add_library(simulation src/measurement_simulator.cc)
target_link_libraries(mbfuse_simulation PUBLIC mbfuse::estimator)
