# Frontends: what measures, from images and SDKs (docs/architecture.md, "Layout and dependency
# rules"). The building they measure against is in building/.
set(MBFUSE_COMPONENT frontends)  # The package component (cmake/mbfuseConfig.cmake.in).

add_subdirectory(io)
add_subdirectory(depth_model)
add_subdirectory(model_tracker)
add_subdirectory(localization)
add_subdirectory(odometry)
add_subdirectory(pipeline)
add_subdirectory(mapping)
