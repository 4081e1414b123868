# A run of the pipeline over a sequence (docs/architecture.md, "Layout and dependency rules"): the
# reader for a path, the config file, the loop over frames with its report, and a run's files.
# The pipeline itself knows frames only.
set(MBFUSE_COMPONENT frontends)  # The package component (cmake/mbfuseConfig.cmake.in).
mbfuse_add_library(runner src/run.cc src/report_recorder.cc src/consistency.cc src/config.cc src/sequence_source.cc
  src/run_files.cc src/option_table.cc src/option_declarations.cc src/option_declarations_frontends.cc)
target_link_libraries(mbfuse_runner PUBLIC mbfuse::pipeline mbfuse::io mbfuse::common nlohmann_json::nlohmann_json
  PRIVATE mbfuse::evaluation mbfuse::model mbfuse::geometry opencv_core)
if(MBFUSE_HAVE_OPENNI2)
  target_link_libraries(mbfuse_runner PRIVATE mbfuse::openni2)
  target_compile_definitions(mbfuse_runner PRIVATE MBFUSE_HAVE_OPENNI2)
endif()
