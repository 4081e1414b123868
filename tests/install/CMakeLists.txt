add_test(NAME install.ConsumersFindTheComponentsTheyNeed
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DEXAMPLE_SOURCE=${PROJECT_SOURCE_DIR}/examples/embed_estimator/main.cc
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DGENERATOR=${CMAKE_GENERATOR}
    "-DSANITIZE=${MBFUSE_SANITIZE}"
    -DFRONTENDS=${MBFUSE_BUILD_FRONTENDS}
    -DROS=${MBFUSE_HAVE_ROS}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install.ConsumersFindTheComponentsTheyNeed PROPERTIES LABELS "unit" TIMEOUT 300)
