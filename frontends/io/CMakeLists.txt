# Sequence readers and writers: TUM RGB-D folders, ViSP's Castle-simu, OpenNI2 (when found), and an
# IMU's readings and calibration beside them; lens distortion taken out of frames as they are read.
mbfuse_add_library(io src/frame_source.cc src/tum_sequence.cc src/visp_castle_sequence.cc
  src/visp_rgbd_sequence.cc
  src/read_ahead_source.cc
  src/depth_registration.cc
  src/lens_undistortion.cc
  src/imu_file.cc)
find_package(Threads REQUIRED)  # ReadAheadSource's reader thread.
target_link_libraries(mbfuse_io PUBLIC mbfuse::geometry mbfuse::common opencv_core
  PRIVATE opencv_imgcodecs opencv_imgproc opencv_calib3d Threads::Threads)

# OpenNI2 (live sensors and .oni playback) when the library is installed.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(OPENNI2 QUIET libopenni2)
endif()
if(OPENNI2_FOUND)
  mbfuse_add_library(openni2 src/openni2_source.cc)
  # Plain library name and include path (not an imported target) so the exported package needs
  # nothing but the library itself.
  target_include_directories(mbfuse_openni2 SYSTEM PRIVATE ${OPENNI2_INCLUDE_DIRS})
  target_link_libraries(mbfuse_openni2 PUBLIC mbfuse::io PRIVATE ${OPENNI2_LIBRARIES} opencv_imgproc)
  set(MBFUSE_HAVE_OPENNI2 ON CACHE INTERNAL "OpenNI2 support is built")
  set(MBFUSE_OPENNI2_INCLUDE_DIRS "${OPENNI2_INCLUDE_DIRS}" CACHE INTERNAL "")
  set(MBFUSE_OPENNI2_LIBRARIES "${OPENNI2_LIBRARIES}" CACHE INTERNAL "")
  message(STATUS "mbfuse: OpenNI2 found, building mbfuse::openni2")
else()
  set(MBFUSE_HAVE_OPENNI2 OFF CACHE INTERNAL "OpenNI2 support is built")
  message(STATUS "mbfuse: OpenNI2 not found, no live-sensor or .oni support")
endif()
