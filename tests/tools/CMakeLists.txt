# Every executable answers --help, and bad input gives a non-zero exit with one clear line.
if(MBFUSE_BUILD_TOOLS AND MBFUSE_BUILD_FRONTENDS)
  set(bad_dir ${CMAKE_CURRENT_BINARY_DIR}/no_such_folder)
  foreach(tool mbfuse_gen mbfuse_run mbfuse_bench mbfuse_eval mbfuse_c2m mbfuse_tin2poly)
    add_test(NAME tools.${tool}.help COMMAND ${tool} --help)
    set_tests_properties(tools.${tool}.help PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "--")
  endforeach()
  add_test(NAME tools.mbfuse_gen.unknown_scenario COMMAND mbfuse_gen --scenario moon --out ${bad_dir} --frames 1)
  add_test(NAME tools.mbfuse_run.missing_sequence COMMAND mbfuse_run --sequence ${bad_dir} --out ${bad_dir}_out)
  add_test(NAME tools.mbfuse_bench.missing_sequence COMMAND mbfuse_bench --sequences ${bad_dir} --out ${bad_dir}_out)
  add_test(NAME tools.mbfuse_eval.missing_files COMMAND mbfuse_eval --estimate ${bad_dir}/a.txt --groundtruth ${bad_dir}/b.txt)
  add_test(NAME tools.mbfuse_c2m.missing_files COMMAND mbfuse_c2m --cloud ${bad_dir}/c.ply --mesh ${bad_dir}/m.ply)
  add_test(NAME tools.mbfuse_tin2poly.missing_mesh COMMAND mbfuse_tin2poly --in ${bad_dir}/m.ply --out ${bad_dir}/m.cao)
  set_tests_properties(tools.mbfuse_gen.unknown_scenario tools.mbfuse_run.missing_sequence
    tools.mbfuse_bench.missing_sequence tools.mbfuse_eval.missing_files tools.mbfuse_c2m.missing_files
    tools.mbfuse_tin2poly.missing_mesh PROPERTIES LABELS unit WILL_FAIL TRUE)
endif()
