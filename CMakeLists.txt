cmake_minimum_required(VERSION 3.24)
project(mbfuse VERSION 0.1.0 LANGUAGES CXX)

if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MBFUSE_BUILD_TESTS "Build the GoogleTest suites" ${PROJECT_IS_TOP_LEVEL})
option(MBFUSE_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(MBFUSE_BUILD_BENCHMARKS "Build the benchmark executables" ${PROJECT_IS_TOP_LEVEL})
option(MBFUSE_BUILD_TOOLS "Build the command-line tools (mbfuse_gen, mbfuse_run, mbfuse_bench, ...)" ${PROJECT_IS_TOP_LEVEL})
option(MBFUSE_WERROR "Treat warnings as errors" OFF)
set(MBFUSE_SANITIZE "" CACHE STRING "Sanitizers for the whole build, e.g. address,undefined (the asan-ubsan preset)")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(MbfuseHelpers)
mbfuse_enable_sanitizers("${MBFUSE_SANITIZE}")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)

add_subdirectory(factors)
add_subdirectory(estimator)
add_subdirectory(common)
add_subdirectory(evaluation)
if(MBFUSE_BUILD_TESTS OR MBFUSE_BUILD_BENCHMARKS OR MBFUSE_BUILD_TOOLS)
  add_subdirectory(simulation/measurement_streams)
endif()

if(MBFUSE_BUILD_TOOLS OR MBFUSE_BUILD_BENCHMARKS)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
endif()
# The frontends need OpenCV and Embree; a navigation stack can build the estimator alone.
option(MBFUSE_BUILD_FRONTENDS "Build the frontends (sequences, renderer, trackers)" ON)
if(MBFUSE_BUILD_FRONTENDS)
  find_package(nlohmann_json 3 REQUIRED)
  # camera.yaml and the pipeline config: a parser that cannot loop (README, "Dependencies").
  find_package(yaml-cpp 0.7 REQUIRED)
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d rgbd videoio)
  find_package(embree 3 REQUIRED)
  add_subdirectory(building)
  add_subdirectory(frontends)
  add_subdirectory(runner)
  add_subdirectory(simulation/sim)
endif()

if(MBFUSE_BUILD_TOOLS AND MBFUSE_BUILD_FRONTENDS)
  add_subdirectory(tools)
endif()
if(MBFUSE_BUILD_BENCHMARKS OR MBFUSE_BUILD_TOOLS)
  add_subdirectory(benchmarks)
endif()
if(MBFUSE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
# The ROS 1 node and bag writer, when ROS 1 is installed (ros/CMakeLists.txt says what it needs).
option(MBFUSE_BUILD_ROS "Build mbfuse_node and mbfuse_to_bag if ROS 1 is found" ON)
set(MBFUSE_HAVE_ROS OFF)
if(MBFUSE_BUILD_ROS AND MBFUSE_BUILD_TOOLS AND MBFUSE_BUILD_FRONTENDS)
  add_subdirectory(ros)
endif()
if(MBFUSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
option(MBFUSE_BUILD_FUZZERS "Build the reader fuzz harnesses (replayers unless MBFUSE_FUZZ)" ${MBFUSE_BUILD_TESTS})
if(MBFUSE_BUILD_FUZZERS AND MBFUSE_BUILD_FRONTENDS)
  enable_testing()
  add_subdirectory(fuzz)
endif()

# Package export, one component per export set: find_package(mbfuse COMPONENTS estimator) needs
# Eigen and Ceres only; evaluation adds nothing; frontends needs the SDKs (docs/architecture.md).
get_property(MBFUSE_COMPONENTS GLOBAL PROPERTY MBFUSE_COMPONENTS)
list(REMOVE_DUPLICATES MBFUSE_COMPONENTS)
foreach(component ${MBFUSE_COMPONENTS})
  install(EXPORT mbfuse_${component}Targets NAMESPACE mbfuse:: FILE mbfuse_${component}Targets.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mbfuse)
endforeach()
configure_package_config_file(cmake/mbfuseConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mbfuseConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mbfuse)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mbfuseConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mbfuseConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/mbfuseConfigVersion.cmake
              cmake/FindIfcPlusPlus.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mbfuse)
