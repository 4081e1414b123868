add_executable(mbfuse_gen gen/main.cc)
target_link_libraries(mbfuse_gen PRIVATE mbfuse::sim mbfuse::evaluation CLI11::CLI11)
mbfuse_set_warnings(mbfuse_gen)

# The results viewer's page writer and the results table, shared by mbfuse_run and mbfuse_bench.
add_library(mbfuse_viewer STATIC viewer/viewer.cc viewer/results_table.cc)
target_include_directories(mbfuse_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/viewer)
target_link_libraries(mbfuse_viewer PUBLIC mbfuse::model mbfuse::model_import mbfuse::geometry mbfuse::evaluation
  nlohmann_json::nlohmann_json)
# The page's template and the vendored three.js are read from the source tree at run time.
target_compile_definitions(mbfuse_viewer PRIVATE MBFUSE_VIEWER_ASSETS_DIR="${PROJECT_SOURCE_DIR}")
mbfuse_set_warnings(mbfuse_viewer)

# The configuration options mbfuse_run and mbfuse_bench share (--config, --set, --print-config).
add_library(mbfuse_config_options STATIC options/config_options.cc)
target_include_directories(mbfuse_config_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/options)
target_link_libraries(mbfuse_config_options PUBLIC mbfuse::runner CLI11::CLI11)
mbfuse_set_warnings(mbfuse_config_options)

add_executable(mbfuse_run run/main.cc run/overlays.cc)
target_link_libraries(mbfuse_run PRIVATE mbfuse_viewer mbfuse_config_options mbfuse::runner mbfuse::model mbfuse::model_import mbfuse::mapping mbfuse::io mbfuse::evaluation
  CLI11::CLI11 opencv_core
  opencv_imgproc opencv_imgcodecs opencv_videoio)
mbfuse_set_warnings(mbfuse_run)

add_executable(mbfuse_bench bench/main.cc bench/plots.cc)
target_link_libraries(mbfuse_bench PRIVATE mbfuse_viewer mbfuse_config_options mbfuse::runner mbfuse::model_import mbfuse::io mbfuse::evaluation CLI11::CLI11 opencv_core)
mbfuse_set_warnings(mbfuse_bench)

add_executable(mbfuse_eval eval/main.cc)
target_link_libraries(mbfuse_eval PRIVATE mbfuse::evaluation CLI11::CLI11)
mbfuse_set_warnings(mbfuse_eval)

add_executable(mbfuse_c2m c2m/main.cc)
target_link_libraries(mbfuse_c2m PRIVATE mbfuse::mapping mbfuse::geometry mbfuse::model_import mbfuse::evaluation CLI11::CLI11 nlohmann_json::nlohmann_json)
mbfuse_set_warnings(mbfuse_c2m)

add_executable(mbfuse_tin2poly tin2poly/main.cc)
target_link_libraries(mbfuse_tin2poly PRIVATE mbfuse::model mbfuse::model_import mbfuse::geometry mbfuse::common CLI11::CLI11)
mbfuse_set_warnings(mbfuse_tin2poly)
