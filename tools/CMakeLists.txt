add_executable(mbfuse_gen gen/main.cc)
target_link_libraries(mbfuse_gen PRIVATE mbfuse::sim mbfuse::evaluation CLI11::CLI11)
mbfuse_set_warnings(mbfuse_gen)
