add_executable(embed_estimator embed_estimator/main.cc)
target_link_libraries(embed_estimator PRIVATE mbfuse::estimator)
mbfuse_set_warnings(embed_estimator)
