# cmake -DREFERENCE=<mbfuse_visp_reference_bench> -DRUN=<mbfuse_run> -DEVAL=<mbfuse_eval>
#       -DCASTEL=<mbt-depth/castel> -DOUT=<dir> -P castel_against_visp.cmake
# ViSP's real castel recording: ViSP's own vpMbGenericTracker (edges + dense depth, the
# recording's XML settings) gives the reference trajectory; mbfuse_run's tracker alone (model
# mode, from chateau.0.pos) must follow it within 2 mm (median) on all 30 frames.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
include(${CMAKE_CURRENT_LIST_DIR}/run_or_fail.cmake)
run_or_fail(reference ${REFERENCE} --sequence ${CASTEL} --out ${OUT}/visp.txt)
run_or_fail(mbfuse_run ${RUN} --sequence ${CASTEL} --init pose --mode model --out ${OUT}/run --quiet)
run_or_fail(mbfuse_eval ${EVAL} --estimate ${OUT}/run/trajectory.txt --groundtruth ${OUT}/visp.txt)
message("${output}")
string(REGEX MATCH "matched ([0-9]+) of" _ "${output}")
if(NOT CMAKE_MATCH_1 EQUAL 30)
  message(FATAL_ERROR "${CMAKE_MATCH_1} of 30 frames have a pose in both")
endif()
string(REGEX MATCH "ate_median_m ([0-9.]+)" _ "${output}")
if(CMAKE_MATCH_1 GREATER 0.002)
  message(FATAL_ERROR "median ${CMAKE_MATCH_1} m from ViSP's own tracker (limit 0.002 m)")
endif()
