# A user's project: finds the installed mbfuse and builds the embedding example against it.
cmake_minimum_required(VERSION 3.24)
project(mbfuse_consumer LANGUAGES CXX)
find_package(mbfuse 0.1 REQUIRED)
add_executable(consumer ${EXAMPLE_SOURCE})
target_link_libraries(consumer PRIVATE mbfuse::estimator)
