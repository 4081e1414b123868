set(MBFUSE_COMPONENT estimator)  # The package component (cmake/mbfuseConfig.cmake.in).
mbfuse_add_library(factors src/sqrt_information.cc src/partial_absolute_pose_factor.cc
  src/imu_preintegration.cc src/imu_factor.cc)
target_link_libraries(mbfuse_factors PUBLIC Ceres::ceres Eigen3::Eigen)
