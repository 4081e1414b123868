# RGB-D visual odometry: features (ORB/SIFT) + RANSAC + Ceres, and OpenCV contrib's dense odometry.
mbfuse_add_library(odometry src/feature_odometry.cc src/motion_estimation.cc src/dense_odometry.cc)
target_link_libraries(mbfuse_odometry PUBLIC mbfuse::io mbfuse::estimator
  PRIVATE opencv_features2d opencv_imgproc opencv_rgbd Ceres::ceres)
