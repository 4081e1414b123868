set(MBFUSE_COMPONENT evaluation)  # The package component (cmake/mbfuseConfig.cmake.in).
# What every component shares and the estimator does not need: stamped poses and TUM trajectory
# files, stamp association, timing and sample statistics, a worker thread, files written whole
# (atomic_file.h), Ctrl-C as a request to stop (interrupt_request.h) and the readings a simulated
# IMU gives along a known motion (imu_simulator.h, for mbfuse_gen, the stream simulator and tests).
mbfuse_add_library(common src/statistics.cc src/tum_trajectory.cc src/stamp_association.cc
  src/worker_thread.cc src/process_memory.cc src/atomic_file.cc src/interrupt_request.cc
  src/imu_simulator.cc)
find_package(Threads REQUIRED)
target_link_libraries(mbfuse_common PUBLIC mbfuse::factors PRIVATE Threads::Threads)
