add_executable(mbfuse_sim_bench sim_bench/main.cc sim_bench/sim_bench_runner.cc)
target_link_libraries(mbfuse_sim_bench PRIVATE
  mbfuse::estimator mbfuse::measurement_streams mbfuse::evaluation CLI11::CLI11 nlohmann_json::nlohmann_json)
mbfuse_set_warnings(mbfuse_sim_bench)

# An hour of measurements through one fuser: memory, per-update time and window over time.
add_executable(mbfuse_soak_bench soak_bench.cc)
target_link_libraries(mbfuse_soak_bench PRIVATE
  mbfuse::estimator mbfuse::measurement_streams mbfuse::common CLI11::CLI11 nlohmann_json::nlohmann_json)
mbfuse_set_warnings(mbfuse_soak_bench)

if(MBFUSE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(smoother_benchmark estimator_benchmark.cc)
  target_link_libraries(smoother_benchmark PRIVATE mbfuse::estimator mbfuse::measurement_streams benchmark::benchmark)
  mbfuse_set_warnings(smoother_benchmark)
endif()

if(MBFUSE_BUILD_FRONTENDS)
  add_executable(mbfuse_render_bench render_bench.cc)
  target_link_libraries(mbfuse_render_bench PRIVATE mbfuse::sim mbfuse::evaluation CLI11::CLI11
    nlohmann_json::nlohmann_json opencv_core)
  mbfuse_set_warnings(mbfuse_render_bench)
endif()

if(MBFUSE_BUILD_FRONTENDS)
  # A bigger building from copies of a model, for the scale measurements.
  add_executable(mbfuse_tile_model tile_model.cc)
  target_link_libraries(mbfuse_tile_model PRIVATE mbfuse::model CLI11::CLI11)
  mbfuse_set_warnings(mbfuse_tile_model)
  add_executable(mbfuse_tracker_bench tracker_bench.cc)
  target_link_libraries(mbfuse_tracker_bench PRIVATE mbfuse::model_tracker mbfuse::model
    mbfuse::evaluation mbfuse::runner CLI11::CLI11 nlohmann_json::nlohmann_json)
  mbfuse_set_warnings(mbfuse_tracker_bench)
  # ViSP's own tracker alone, as its example runs it: the reference for ViSP's RGB-D recordings.
  find_package(VISP 3.5 REQUIRED COMPONENTS visp_core visp_io visp_mbt)
  add_executable(mbfuse_visp_reference_bench visp_reference_bench.cc)
  target_link_libraries(mbfuse_visp_reference_bench PRIVATE mbfuse::io mbfuse::common visp_core
    visp_io visp_mbt CLI11::CLI11)
  mbfuse_set_warnings(mbfuse_visp_reference_bench)
  add_executable(mbfuse_import_bench import_bench.cc)
  target_link_libraries(mbfuse_import_bench PRIVATE mbfuse::model_import mbfuse::model_tracker
    mbfuse::common CLI11::CLI11)
  target_compile_definitions(mbfuse_import_bench PRIVATE MBFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  mbfuse_set_warnings(mbfuse_import_bench)
endif()

if(MBFUSE_BUILD_FRONTENDS)
  add_executable(mbfuse_odometry_bench odometry_bench.cc)
  target_link_libraries(mbfuse_odometry_bench PRIVATE mbfuse::odometry mbfuse::evaluation
    CLI11::CLI11 nlohmann_json::nlohmann_json opencv_core)
  mbfuse_set_warnings(mbfuse_odometry_bench)
endif()

if(MBFUSE_BUILD_FRONTENDS)
  add_executable(mbfuse_c2m_bench c2m_bench.cc)
  target_link_libraries(mbfuse_c2m_bench PRIVATE mbfuse::mapping mbfuse::evaluation)
  mbfuse_set_warnings(mbfuse_c2m_bench)
endif()

if(MBFUSE_BUILD_FRONTENDS)
  add_executable(mbfuse_localization_bench localization_bench.cc)
  target_link_libraries(mbfuse_localization_bench PRIVATE mbfuse::runner mbfuse::evaluation
    CLI11::CLI11 nlohmann_json::nlohmann_json)
  mbfuse_set_warnings(mbfuse_localization_bench)
endif()

if(MBFUSE_BUILD_FRONTENDS)
  add_executable(mbfuse_speed_bench speed_bench.cc)
  target_link_libraries(mbfuse_speed_bench PRIVATE mbfuse::runner mbfuse::evaluation mbfuse::model
    CLI11::CLI11 nlohmann_json::nlohmann_json opencv_core)
  mbfuse_set_warnings(mbfuse_speed_bench)
endif()

# PNG decoders against OpenCV's libpng (benchmarks/README.md, "Decoding PNG"); only where both
# are installed (apt-get install libspng-dev libdeflate-dev): neither is a dependency of mbfuse.
find_library(MBFUSE_SPNG_LIBRARY spng)
find_library(MBFUSE_DEFLATE_LIBRARY deflate)
find_path(MBFUSE_SPNG_INCLUDE spng.h)
find_path(MBFUSE_DEFLATE_INCLUDE libdeflate.h)
if(MBFUSE_BUILD_FRONTENDS AND MBFUSE_SPNG_LIBRARY AND MBFUSE_DEFLATE_LIBRARY AND MBFUSE_SPNG_INCLUDE
   AND MBFUSE_DEFLATE_INCLUDE)
  add_executable(mbfuse_png_decode_bench png_decode_bench.cc)
  target_include_directories(mbfuse_png_decode_bench PRIVATE ${MBFUSE_SPNG_INCLUDE}
    ${MBFUSE_DEFLATE_INCLUDE})
  target_link_libraries(mbfuse_png_decode_bench PRIVATE ${MBFUSE_SPNG_LIBRARY}
    ${MBFUSE_DEFLATE_LIBRARY} opencv_core opencv_imgcodecs opencv_imgproc CLI11::CLI11)
  mbfuse_set_warnings(mbfuse_png_decode_bench)
endif()
