# Installs the build tree into a scratch prefix, then, as two users would:
#  1. builds the estimator example with find_package(mbfuse COMPONENTS estimator) while OpenCV,
#     ViSP, Embree, nlohmann_json and Coin cannot be found, and runs it (a navigation stack that
#     links the estimator alone needs none of the frontends' SDKs);
#  2. configures a project with find_package(mbfuse) (every component) and checks the frontends'
#     targets exist;
#  3. with ROS, checks that the ROS package folder (share/mbfuse) holds the node, inside the
#     prefix, so that roslaunch finds it.
file(REMOVE_RECURSE ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "failed: ${ARGN}\n${out}\n${err}")
  endif()
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix)
# A sanitized build installs instrumented libraries: the consumer must link the same runtime.
set(sanitizer_flags)
if(SANITIZE)
  set(sanitizer_flags "-DCMAKE_CXX_FLAGS=-fsanitize=${SANITIZE}" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${SANITIZE}")
endif()
set(no_sdks)
foreach(sdk OpenCV VISP embree nlohmann_json Coin)
  list(APPEND no_sdks -DCMAKE_DISABLE_FIND_PACKAGE_${sdk}=ON)
endforeach()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/estimator -G ${GENERATOR}
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DEXAMPLE_SOURCE=${EXAMPLE_SOURCE} -DCMAKE_BUILD_TYPE=Release
    -DMBFUSE_COMPONENTS=estimator ${no_sdks} ${sanitizer_flags})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/estimator)
run(${WORK_DIR}/estimator/consumer)
message(STATUS "the estimator consumer built against the installed package without the SDKs and ran")
if(FRONTENDS)
  run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/all -G ${GENERATOR}
      -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix
      "-DEXPECT_TARGETS=mbfuse::estimator;mbfuse::evaluation;mbfuse::geometry;mbfuse::model;mbfuse::pipeline;mbfuse::model_tracker;mbfuse::runner;mbfuse::sim")
  message(STATUS "find_package(mbfuse) with every component defines the frontends' targets")
endif()
if(ROS)
  set(node ${WORK_DIR}/prefix/share/mbfuse/nodes/mbfuse_node)
  if(NOT IS_SYMLINK ${node} OR NOT EXISTS ${node} OR NOT EXISTS ${WORK_DIR}/prefix/share/mbfuse/package.xml
     OR NOT EXISTS ${WORK_DIR}/prefix/share/mbfuse/launch/mbfuse.launch)
    message(FATAL_ERROR "the installed ROS package is incomplete: ${node} must link to bin/mbfuse_node")
  endif()
  message(STATUS "the installed ROS package holds package.xml, the launch file and the node")
endif()
