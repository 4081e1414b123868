find_package(GTest REQUIRED)
include(GoogleTest)

add_library(mbfuse_testing INTERFACE)
target_include_directories(mbfuse_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mbfuse_testing INTERFACE mbfuse::estimator GTest::gtest GTest::gmock GTest::gtest_main)

# A sanitizer's report fails the test even where the process still exits 0 (a report from another
# thread while the process exits, after gtest printed PASSED).
set(MBFUSE_SANITIZER_FAILURE "")
if(MBFUSE_SANITIZE)
  set(MBFUSE_SANITIZER_FAILURE FAIL_REGULAR_EXPRESSION "AddressSanitizer|LeakSanitizer|runtime.error:")
endif()

# mbfuse_add_test_suite(name LABEL unit|slow SOURCES ...): one executable per module.
function(mbfuse_add_test_suite name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE mbfuse_testing)
  mbfuse_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${ARG_LABEL}
    ${MBFUSE_SANITIZER_FAILURE})
endfunction()

mbfuse_add_test_suite(factors_test LABEL unit SOURCES
  factors/pose3_test.cc
  factors/pose3_manifold_test.cc
  factors/sqrt_information_test.cc
  factors/pose_factors_test.cc
  factors/partial_factors_test.cc
  factors/partial_absolute_pose_factor_test.cc
  factors/marginalization_prior_factor_test.cc
  factors/imu_factor_test.cc
  factors/correlated_absolute_pose_factor_test.cc)

mbfuse_add_test_suite(estimator_test LABEL unit SOURCES
  estimator/chi_squared_test.cc
  estimator/linearization_test.cc
  estimator/input_contract_test.cc
  estimator/smoother_test.cc
  estimator/filter_fuser_test.cc
  estimator/gate_closed_form_test.cc
  estimator/loop_closure_test.cc
  estimator/partial_absolute_test.cc
  estimator/model_only_fuser_test.cc
  estimator/imu_smoother_test.cc
  estimator/inertial_filter_test.cc
  estimator/imu_streams_test.cc)
target_link_libraries(estimator_test PRIVATE mbfuse::measurement_streams)

# Monte Carlo tests: seconds each, labelled slow; CI runs them too.
mbfuse_add_test_suite(estimator_slow_test LABEL slow SOURCES
  estimator/consistency_test.cc
  estimator/gating_test.cc
  estimator/imu_consistency_test.cc
  estimator/correlated_absolute_test.cc)
target_link_libraries(estimator_slow_test PRIVATE mbfuse::measurement_streams mbfuse::evaluation)

mbfuse_add_test_suite(evaluation_test LABEL unit SOURCES
  evaluation/association_test.cc
  evaluation/alignment_test.cc
  evaluation/trajectory_metrics_test.cc)
target_link_libraries(evaluation_test PRIVATE mbfuse::evaluation)

add_subdirectory(install)
add_subdirectory(tools)

if(MBFUSE_BUILD_FRONTENDS)
  mbfuse_add_test_suite(frontends_test LABEL unit SOURCES
    frontends/geometry_test.cc
    frontends/io_test.cc
    frontends/read_ahead_test.cc
    frontends/renderer_test.cc
    frontends/scenario_test.cc
    frontends/sequence_test.cc
    frontends/pipeline_config_test.cc
    frontends/option_table_test.cc
    frontends/consistency_test.cc
    frontends/tin_to_polygon_test.cc
    frontends/model_projection_test.cc
    frontends/motion_prior_test.cc
    frontends/model_files_test.cc
    frontends/model_section_test.cc
    frontends/world_changes_test.cc
    frontends/sensor_profile_test.cc
    frontends/imu_file_test.cc
    frontends/lens_distortion_test.cc
    frontends/people_test.cc)
  target_link_libraries(frontends_test PRIVATE mbfuse::sim mbfuse::io mbfuse::model mbfuse::runner
    opencv_imgcodecs opencv_imgproc)
  target_compile_definitions(frontends_test PRIVATE MBFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The building importer, and ViSP loading what it writes (the shared IFC buildings are in
  # tests/data/buildings).
  mbfuse_add_test_suite(model_import_test LABEL unit SOURCES frontends/model_import_test.cc)
  target_link_libraries(model_import_test PRIVATE mbfuse::model_import)
  target_compile_definitions(model_import_test PRIVATE MBFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  mbfuse_add_test_suite(walkthrough_test LABEL unit SOURCES frontends/walkthrough_test.cc)
  target_link_libraries(walkthrough_test PRIVATE mbfuse::sim mbfuse::model_import)
  target_compile_definitions(walkthrough_test PRIVATE MBFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

if(MBFUSE_BUILD_FRONTENDS AND MBFUSE_HAVE_OPENNI2)
  # Not via mbfuse_add_test_suite: these run alone and with a timeout. OpenNI2 2.2's Dummy
  # driver thread crashed (twice, in ctest -j2 next to the heavier suites) or hung (with both
  # cores busy: reproduced with two busy loops beside it) inside libOpenNI2 while a recording is
  # made and closed; alone it passed 40 of 40.
  add_executable(openni2_test frontends/openni2_test.cc)
  target_link_libraries(openni2_test PRIVATE mbfuse_testing)
  mbfuse_set_warnings(openni2_test)
  gtest_discover_tests(openni2_test DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS unit RUN_SERIAL TRUE TIMEOUT 120 ${MBFUSE_SANITIZER_FAILURE})
  target_include_directories(openni2_test SYSTEM PRIVATE ${MBFUSE_OPENNI2_INCLUDE_DIRS})
  target_link_libraries(openni2_test PRIVATE mbfuse::openni2 ${MBFUSE_OPENNI2_LIBRARIES})
  # The recording the unplayable-file test needs, made in a process of its own.
  add_executable(openni2_record_dummy frontends/openni2_record_dummy.cc)
  mbfuse_set_warnings(openni2_record_dummy)
  target_include_directories(openni2_record_dummy SYSTEM PRIVATE ${MBFUSE_OPENNI2_INCLUDE_DIRS})
  target_link_libraries(openni2_record_dummy PRIVATE ${MBFUSE_OPENNI2_LIBRARIES})
  add_dependencies(openni2_test openni2_record_dummy)
  target_compile_definitions(openni2_test PRIVATE
    MBFUSE_OPENNI2_RECORD_DUMMY="$<TARGET_FILE:openni2_record_dummy>")
endif()

# ViSP checks of our files (the model tracker frontend builds on them).
if(MBFUSE_BUILD_FRONTENDS)
  find_package(VISP 3.5 REQUIRED COMPONENTS visp_core visp_mbt)
  mbfuse_add_test_suite(visp_model_test LABEL unit SOURCES frontends/visp_model_test.cc)
  target_link_libraries(visp_model_test PRIVATE mbfuse::sim mbfuse::evaluation mbfuse::model_tracker
    mbfuse::model_import visp_core visp_mbt opencv_imgproc)
  target_compile_definitions(visp_model_test PRIVATE MBFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(visp_model_test PRIVATE ${PROJECT_SOURCE_DIR}/frontends/model_tracker/src)
endif()

if(MBFUSE_BUILD_FRONTENDS)
  mbfuse_add_test_suite(depth_model_test LABEL unit SOURCES frontends/depth_model_test.cc)
  target_link_libraries(depth_model_test PRIVATE mbfuse::depth_model mbfuse::sim)
endif()

if(MBFUSE_BUILD_FRONTENDS)
  mbfuse_add_test_suite(localization_test LABEL unit SOURCES frontends/localization_test.cc)
  target_link_libraries(localization_test PRIVATE mbfuse::localization mbfuse::sim mbfuse::estimator)
endif()

if(MBFUSE_BUILD_FRONTENDS)
  mbfuse_add_test_suite(model_tracker_test LABEL unit SOURCES frontends/model_tracker_test.cc
    frontends/model_edges_test.cc frontends/pose_from_points_test.cc
    frontends/tracker_gates_test.cc)
  target_link_libraries(model_tracker_test PRIVATE mbfuse::model_tracker mbfuse::sim mbfuse::model)
  target_compile_definitions(model_tracker_test PRIVATE MBFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # model_edges_test checks the tracker's private covariance code.
  target_include_directories(model_tracker_test PRIVATE ${PROJECT_SOURCE_DIR}/frontends/model_tracker/src)
endif()

if(MBFUSE_BUILD_FRONTENDS)
  mbfuse_add_test_suite(odometry_test LABEL unit SOURCES frontends/odometry_test.cc
    frontends/odometry_moving_object_test.cc)
  target_link_libraries(odometry_test PRIVATE mbfuse::odometry mbfuse::sim mbfuse::evaluation)
  mbfuse_add_test_suite(odometry_slow_test LABEL slow SOURCES frontends/odometry_calibration_test.cc)
  mbfuse_add_test_suite(depth_alignment_slow_test LABEL slow SOURCES
    frontends/depth_alignment_calibration_test.cc)
  target_link_libraries(depth_alignment_slow_test PRIVATE mbfuse::depth_model mbfuse::sim)
  target_link_libraries(odometry_slow_test PRIVATE mbfuse::odometry mbfuse::sim mbfuse::evaluation)
endif()

if(MBFUSE_BUILD_FRONTENDS)
  mbfuse_add_test_suite(pipeline_test LABEL slow SOURCES frontends/pipeline_test.cc
    frontends/pipeline_threads_test.cc)
  target_link_libraries(pipeline_test PRIVATE mbfuse::runner mbfuse::sim opencv_imgcodecs)
  # The pipeline's private odometry-ahead class, tested on its own.
  target_include_directories(pipeline_test PRIVATE ${PROJECT_SOURCE_DIR}/frontends/pipeline/src)
  mbfuse_add_test_suite(localization_pipeline_test LABEL slow SOURCES
    frontends/localization_pipeline_test.cc)
  target_link_libraries(localization_pipeline_test PRIVATE mbfuse::runner mbfuse::sim
    mbfuse::evaluation)
  target_compile_definitions(localization_pipeline_test PRIVATE
    MBFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

if(MBFUSE_BUILD_FRONTENDS)
  mbfuse_add_test_suite(mapping_test LABEL unit SOURCES frontends/mapping_test.cc)
  target_link_libraries(mapping_test PRIVATE mbfuse::mapping mbfuse::sim)
endif()

# The ROS node's conversions and input checks (no ROS master needed); the node's integration
# tests are in ros/, labelled ros.
if(MBFUSE_HAVE_ROS)
  mbfuse_add_test_suite(ros_test LABEL unit SOURCES ros/conversions_test.cc
    ros/measurement_input_test.cc ros/image_input_test.cc ros/imu_input_test.cc)
  target_link_libraries(ros_test PRIVATE mbfuse_ros_bridge)
  # Like the other tools: --help, and a clear non-zero exit for a sequence that is not there.
  foreach(tool mbfuse_to_bag mbfuse_ros_latency_bench)
    add_test(NAME tools.${tool}.help COMMAND ${tool} --help)
    set_tests_properties(tools.${tool}.help PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "--")
  endforeach()
  add_test(NAME tools.mbfuse_to_bag.missing_sequence
           COMMAND mbfuse_to_bag ${CMAKE_CURRENT_BINARY_DIR}/no_such_sequence ${CMAKE_CURRENT_BINARY_DIR}/x.bag)
  set_tests_properties(tools.mbfuse_to_bag.missing_sequence PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "mbfuse_to_bag: .*no_such_sequence")
endif()
if(MBFUSE_HAVE_ROS)
  # One process for the end-to-end tests, so that they share one ROS master and one
  # generated sequence (a minute to render). .ci/run runs label ros when ROS is installed.
  add_executable(ros_node_test ros/node_test.cc ros/node_robustness_test.cc ros/node_imu_test.cc
    ${PROJECT_SOURCE_DIR}/benchmarks/sim_bench/sim_bench_runner.cc)
  target_include_directories(ros_node_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/ros
    ${PROJECT_SOURCE_DIR}/benchmarks/sim_bench)
  target_link_libraries(ros_node_test PRIVATE mbfuse_ros_bridge mbfuse::measurement_streams
    mbfuse::evaluation GTest::gtest GTest::gtest_main)
  target_compile_definitions(ros_node_test PRIVATE MBFUSE_NODE="$<TARGET_FILE:mbfuse_node>"
    MBFUSE_TO_BAG="$<TARGET_FILE:mbfuse_to_bag>" MBFUSE_GEN="$<TARGET_FILE:mbfuse_gen>"
    MBFUSE_ROS_PACKAGE_PATH="${PROJECT_BINARY_DIR}/ros/package")
  mbfuse_set_warnings(ros_node_test)
  add_test(NAME ros.mbfuse_node.EndToEnd COMMAND ros_node_test)
  # Alone: at half speed the node must keep up, which it cannot promise beside two other tests.
  set_tests_properties(ros.mbfuse_node.EndToEnd PROPERTIES LABELS ros TIMEOUT 900 RUN_SERIAL TRUE)
endif()
