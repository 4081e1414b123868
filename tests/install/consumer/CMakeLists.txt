# A user's project: finds the installed mbfuse and builds the embedding example against it.
# MBFUSE_COMPONENTS picks the package components (empty: all).
cmake_minimum_required(VERSION 3.24)
project(mbfuse_consumer LANGUAGES CXX)
find_package(mbfuse 0.1 REQUIRED COMPONENTS ${MBFUSE_COMPONENTS})
if(EXAMPLE_SOURCE)
  add_executable(consumer ${EXAMPLE_SOURCE})
  target_link_libraries(consumer PRIVATE mbfuse::estimator)
endif()
foreach(target ${EXPECT_TARGETS})
  if(NOT TARGET ${target})
    message(FATAL_ERROR "find_package(mbfuse) did not define ${target}")
  endif()
endforeach()
