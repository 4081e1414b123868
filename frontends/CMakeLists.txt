# Frontends: everything that touches images, SDKs and files
# (docs/architecture.md, "Layout and dependency rules").
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d rgbd videoio)
find_package(embree 3 REQUIRED)
set(MBFUSE_COMPONENT frontends)  # The package component (cmake/mbfuseConfig.cmake.in).

add_subdirectory(geometry)
add_subdirectory(model)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(depth_model)
add_subdirectory(model_tracker)
add_subdirectory(localization)
add_subdirectory(odometry)
add_subdirectory(pipeline)
add_subdirectory(mapping)
