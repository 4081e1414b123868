# One harness per reader of outside input. With MBFUSE_FUZZ (clang, the fuzz preset) each links
# libFuzzer and runs as a fuzzer; otherwise each links a replayer, and ctest feeds it the committed
# seed corpus and every earlier finding (regressions/), so those stay regression tests everywhere.
option(MBFUSE_FUZZ "Link the harnesses with libFuzzer (needs clang; the fuzz preset)" OFF)

add_library(mbfuse_fuzz_input STATIC fuzz_input.cc)
target_include_directories(mbfuse_fuzz_input PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(mbfuse_fuzz_input PUBLIC cxx_std_17)

set(MBFUSE_FUZZ_HARNESSES)
# mbfuse_add_fuzz_harness(name libraries...): harnesses/<name>.cc, seeds in corpus/<name>/.
function(mbfuse_add_fuzz_harness name)
  add_executable(fuzz_${name} harnesses/${name}.cc)
  target_link_libraries(fuzz_${name} PRIVATE mbfuse_fuzz_input ${ARGN})
  mbfuse_set_warnings(fuzz_${name})
  if(MBFUSE_FUZZ)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(fuzz_${name} PRIVATE replay_main.cc)
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz.${name}.ReplaysCorpusAndFindings COMMAND fuzz_${name} ${inputs})
    set_tests_properties(fuzz.${name}.ReplaysCorpusAndFindings PROPERTIES LABELS unit TIMEOUT 60)  # A hang is a finding too.
  endif()
  set(MBFUSE_FUZZ_HARNESSES ${MBFUSE_FUZZ_HARNESSES} ${name} PARENT_SCOPE)
endfunction()

mbfuse_add_fuzz_harness(cao mbfuse::model)
mbfuse_add_fuzz_harness(ifc mbfuse::model_import)
mbfuse_add_fuzz_harness(gltf mbfuse::model_import)
mbfuse_add_fuzz_harness(init mbfuse::model)
mbfuse_add_fuzz_harness(clicks mbfuse::model)
mbfuse_add_fuzz_harness(ply mbfuse::geometry)
mbfuse_add_fuzz_harness(obj mbfuse::geometry)
mbfuse_add_fuzz_harness(camera_yaml mbfuse::geometry)
mbfuse_add_fuzz_harness(tum_trajectory mbfuse::common)
mbfuse_add_fuzz_harness(tum_index mbfuse::io)
mbfuse_add_fuzz_harness(visp_depth_bin mbfuse::io)
mbfuse_add_fuzz_harness(visp_pose mbfuse::io)
mbfuse_add_fuzz_harness(visp_camera_xml mbfuse::io)
mbfuse_add_fuzz_harness(visp_model mbfuse::model_tracker)
mbfuse_add_fuzz_harness(pipeline_config mbfuse::runner)

add_custom_target(fuzzers)
foreach(name ${MBFUSE_FUZZ_HARNESSES})
  add_dependencies(fuzzers fuzz_${name})
endforeach()
