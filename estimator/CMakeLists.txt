set(MBFUSE_COMPONENT estimator)  # The package component (cmake/mbfuseConfig.cmake.in).
mbfuse_add_library(estimator
  src/chi_squared.cc
  src/filter_fuser.cc
  src/inertial_filter_fuser.cc
  src/inertial_link.cc
  src/fuser_base.cc
  src/fuser_factory.cc
  src/linearization.cc
  src/model_only_fuser.cc
  src/options.cc
  src/sliding_window_smoother.cc
  src/sliding_window_smoother_imu.cc
  src/sliding_window_smoother_absolute.cc
  src/sliding_window_smoother_closures.cc
  src/sliding_window_marginalization.cc
  src/types.cc
  src/validation.cc)
target_link_libraries(mbfuse_estimator PUBLIC mbfuse::factors)
