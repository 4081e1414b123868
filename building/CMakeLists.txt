# The building: the camera and mesh geometry, the model formats and their conversion, and the
# model's ray-cast index; what the tracker, the depth work, the localizer, the renderer and the
# map all use (docs/architecture.md, "Layout and dependency rules").
set(MBFUSE_COMPONENT frontends)  # The package component (cmake/mbfuseConfig.cmake.in).

add_subdirectory(geometry)
add_subdirectory(model)
add_subdirectory(model_import)
