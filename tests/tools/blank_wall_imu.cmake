# cmake -DGEN=<mbfuse_gen> -DRUN=<mbfuse_run> -DOUT=<dir> -DLIMIT=<m> -P blank_wall_imu.cmake
# The IMU through the whole chain: mbfuse_gen renders 10 s of blank_wall (the camera side-steps
# along a wall with no texture, where odometry fails) with a simulated BMI055; mbfuse_run fuses
# imu.txt and imu.yaml, and the IMU alone must carry the frames odometry cannot, to an ATE under
# LIMIT and under the same run's without it (imu.use=0: the motion prior).
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
include(${CMAKE_CURRENT_LIST_DIR}/run_or_fail.cmake)
function(report_value run key result)
  file(READ ${OUT}/${run}/report.json json)
  string(JSON value GET "${json}" ${key})
  set(${result} ${value} PARENT_SCOPE)
endfunction()
run_or_fail(mbfuse_gen ${GEN} --scenario blank_wall --frames 300 --imu bmi055 --out ${OUT}/seq --quiet)
run_or_fail(mbfuse_run ${RUN} --sequence ${OUT}/seq --init groundtruth --out ${OUT}/imu --quiet)
run_or_fail(mbfuse_run ${RUN} --sequence ${OUT}/seq --init groundtruth --set imu.use=0
  --out ${OUT}/no_imu --quiet)
report_value(imu "imu;inertial_states" inertial)
report_value(imu "metrics;ate_rmse_m" with_imu)
report_value(no_imu "metrics;ate_rmse_m" without_imu)
report_value(imu "imu;bias_error_sigmas;gyro" gyro_error_sigmas)  # Fails if it is missing.
report_value(imu "imu;latest_motion;accel_bias_sigma" accel_sigma)
message("gyroscope bias error ${gyro_error_sigmas} sigma; accelerometer bias sigma ${accel_sigma}")
message("IMU alone on ${inertial} frames; ATE ${with_imu} m with the IMU, ${without_imu} m without")
if(inertial LESS 100)
  message(FATAL_ERROR "the IMU carried ${inertial} frames (expected > 100 where odometry fails)")
endif()
if(NOT with_imu LESS LIMIT OR NOT with_imu LESS without_imu)
  message(FATAL_ERROR "ATE ${with_imu} m with the IMU (limit ${LIMIT} m) against ${without_imu} m without")
endif()
