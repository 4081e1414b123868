# mbfuse_bench's plots (the tool's own code, compiled into the test) and the viewer's building.
if(MBFUSE_BUILD_TOOLS AND MBFUSE_BUILD_FRONTENDS)
  mbfuse_add_test_suite(tools_test LABEL unit SOURCES plots_test.cc viewer_mesh_test.cc
    ${PROJECT_SOURCE_DIR}/tools/bench/plots.cc)
  target_include_directories(tools_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/bench)
  target_link_libraries(tools_test PRIVATE mbfuse_viewer mbfuse::evaluation mbfuse::model
    mbfuse::model_import)
  target_compile_definitions(tools_test PRIVATE MBFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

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

# The tools end to end on a 20-frame rendered sequence: generate, run with a map, bench two
# modes, evaluate, measure the map.
if(MBFUSE_BUILD_TOOLS AND MBFUSE_BUILD_FRONTENDS)
  set(seq ${CMAKE_CURRENT_BINARY_DIR}/smoke_sequence)
  set(runs ${CMAKE_CURRENT_BINARY_DIR}/smoke_runs)
  add_test(NAME tools.smoke.generate COMMAND mbfuse_gen --scenario door_sweep --frames 20 --out ${seq} --quiet)
  add_test(NAME tools.smoke.run COMMAND mbfuse_run --sequence ${seq} --mode smoothing --out ${runs}/run --map
    --map-every 2 --overlay-every 10 --config ${PROJECT_SOURCE_DIR}/config/pipeline.yaml --quiet)
  add_test(NAME tools.smoke.bench COMMAND mbfuse_bench --sequences ${seq} --modes reset,smoothing
    --out ${runs}/bench --config ${PROJECT_SOURCE_DIR}/config/pipeline.yaml)
  add_test(NAME tools.smoke.eval COMMAND mbfuse_eval --estimate ${runs}/run/trajectory.txt
    --groundtruth ${seq}/groundtruth.txt --align se3)
  add_test(NAME tools.smoke.c2m COMMAND mbfuse_c2m --cloud ${runs}/run/cloud.ply --mesh ${seq}/model/building.ply
    --json ${runs}/c2m.json)
  add_test(NAME tools.smoke.tin2poly COMMAND mbfuse_tin2poly --in ${seq}/model/building.ply --out ${runs}/b.cao)
  set_tests_properties(tools.smoke.generate PROPERTIES FIXTURES_SETUP smoke_sequence LABELS slow)
  set_tests_properties(tools.smoke.run PROPERTIES FIXTURES_REQUIRED smoke_sequence FIXTURES_SETUP smoke_run
    LABELS slow PASS_REGULAR_EXPRESSION "availability 1.000")
  set_tests_properties(tools.smoke.bench PROPERTIES FIXTURES_REQUIRED smoke_sequence
    FIXTURES_SETUP smoke_bench LABELS slow PASS_REGULAR_EXPRESSION "\\| smoothing \\|")
  set_tests_properties(tools.smoke.eval tools.smoke.c2m PROPERTIES FIXTURES_REQUIRED "smoke_sequence;smoke_run"
    LABELS slow)
  set_tests_properties(tools.smoke.tin2poly PROPERTIES FIXTURES_REQUIRED smoke_sequence LABELS slow
    PASS_REGULAR_EXPRESSION "regions")
endif()

# A generated sequence's sensor.yaml reaches mbfuse_run: a D435 sequence's odometry models the
# D435's depth noise (docs/executables.md, "The sensor beside a recording"), and --set wins.
if(MBFUSE_BUILD_TOOLS AND MBFUSE_BUILD_FRONTENDS)
  set(d435 ${CMAKE_CURRENT_BINARY_DIR}/d435_sequence)
  add_test(NAME tools.sensor_file.generate COMMAND mbfuse_gen --scenario hallway --sensor d435
    --frames 2 --out ${d435} --quiet)
  add_test(NAME tools.sensor_file.read COMMAND mbfuse_run --sequence ${d435} --print-config)
  add_test(NAME tools.sensor_file.set_wins COMMAND mbfuse_run --sequence ${d435}
    --set odometry.depth_sigma_coefficient=0.003 --print-config)
  set_tests_properties(tools.sensor_file.generate PROPERTIES FIXTURES_SETUP d435_sequence
    LABELS slow)
  set_tests_properties(tools.sensor_file.read PROPERTIES FIXTURES_REQUIRED d435_sequence
    LABELS slow PASS_REGULAR_EXPRESSION "depth_sigma_coefficient: 0.004")
  set_tests_properties(tools.sensor_file.set_wins PROPERTIES FIXTURES_REQUIRED d435_sequence
    LABELS slow PASS_REGULAR_EXPRESSION "depth_sigma_coefficient: 0.003")
endif()

# A camera with lens distortion (TUM freiburg1's Kinect), rendered through its lens: the tracker
# alone holds it within a centimetre because the frames are undistorted as they are read (before,
# read as a pinhole camera: 5.1 cm over these 60 frames, 16 cm over the whole hallway in smoothing).
if(MBFUSE_BUILD_TOOLS AND MBFUSE_BUILD_FRONTENDS)
  set(lens ${CMAKE_CURRENT_BINARY_DIR}/lens_sequence)
  add_test(NAME tools.lens_distortion.generate COMMAND mbfuse_gen --scenario hallway --frames 60
    --lens-distortion 0.262383,-0.953104,-0.005358,0.002628,1.163314 --out ${lens} --quiet)
  add_test(NAME tools.lens_distortion.track COMMAND mbfuse_run --sequence ${lens} --mode model
    --out ${CMAKE_CURRENT_BINARY_DIR}/lens_run --quiet)
  set_tests_properties(tools.lens_distortion.generate PROPERTIES FIXTURES_SETUP lens_sequence
    LABELS slow)
  set_tests_properties(tools.lens_distortion.track PROPERTIES FIXTURES_REQUIRED lens_sequence
    LABELS slow PASS_REGULAR_EXPRESSION "availability 1\\.000, ATE 0\\.00[0-9]+ m")
endif()

# A run that cannot start, or in which no frame got a pose, exits non-zero with the reason on
# stderr: clicks one line short of ViSP's tea-box .init, and a tea box the images do not show
# (before, the first gave "availability 0.000, ATE 0.0000 m" and exit 0).
if(MBFUSE_BUILD_TOOLS AND MBFUSE_BUILD_FRONTENDS)
  set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
  set(expect ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake)
  add_test(NAME tools.mbfuse_run.clicks_short_of_init COMMAND ${expect} "3 pixels"
    $<TARGET_FILE:mbfuse_run> --sequence ${seq} --model ${data}/teabox/teabox.cao --out ${runs}/short --quiet)
  add_test(NAME tools.mbfuse_run.no_pose COMMAND ${expect} "no frame got a pose"
    $<TARGET_FILE:mbfuse_run> --sequence ${seq} --model ${data}/teabox_elsewhere/teabox.cao --mode model
    --out ${runs}/elsewhere --quiet)
  set_tests_properties(tools.mbfuse_run.clicks_short_of_init tools.mbfuse_run.no_pose PROPERTIES
    FIXTURES_REQUIRED smoke_sequence LABELS slow)
  # Every reader runs through mbfuse_run, picked from what the path holds: ViSP's own Castle-simu
  # folder, and a live OpenNI2 device (none here: OpenNI2's reason, exit 1).
  add_test(NAME tools.mbfuse_run.castel_against_visp COMMAND ${CMAKE_COMMAND}
    -DREFERENCE=$<TARGET_FILE:mbfuse_visp_reference_bench> -DRUN=$<TARGET_FILE:mbfuse_run>
    -DEVAL=$<TARGET_FILE:mbfuse_eval>
    -DCASTEL=/usr/share/visp-images-data/ViSP-images/mbt-depth/castel
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/castel_against_visp
    -P ${CMAKE_CURRENT_SOURCE_DIR}/castel_against_visp.cmake)
  set_tests_properties(tools.mbfuse_run.castel_against_visp PROPERTIES LABELS unit)
  add_test(NAME tools.mbfuse_run.blank_wall_imu COMMAND ${CMAKE_COMMAND}
    -DGEN=$<TARGET_FILE:mbfuse_gen> -DRUN=$<TARGET_FILE:mbfuse_run>
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/blank_wall_imu -DLIMIT=0.1
    -P ${CMAKE_CURRENT_SOURCE_DIR}/blank_wall_imu.cmake)
  set_tests_properties(tools.mbfuse_run.blank_wall_imu PROPERTIES LABELS slow)
  add_test(NAME tools.mbfuse_run.castle_simu COMMAND mbfuse_run
    --sequence /usr/share/visp-images-data/ViSP-images/mbt-depth/Castle-simu --init groundtruth
    --out ${CMAKE_CURRENT_BINARY_DIR}/castle_run --quiet)
  set_tests_properties(tools.mbfuse_run.castle_simu PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "Castle-simu smoothing: 40 frames, availability 1.000")
  # A building model in any format the importer reads: an IFC file through mbfuse_tin2poly (its
  # storeys listed), the locale trap of the IFC reader (glibc finds no locale under a LOCPATH
  # without one: a clear error, not an empty model), and the sequence's own mesh as mbfuse_run's
  # --model (imported, written for ViSP, tracked).
  set(buildings ${PROJECT_SOURCE_DIR}/tests/data/buildings)
  add_test(NAME tools.mbfuse_tin2poly.ifc COMMAND mbfuse_tin2poly --in ${buildings}/TallBuilding.ifc
    --out ${runs}/tall.cao --mesh ${runs}/tall.ply)
  set_tests_properties(tools.mbfuse_tin2poly.ifc PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "storey Level 6 +at 16.000 m")
  add_test(NAME tools.mbfuse_tin2poly.ifc_without_locale COMMAND ${CMAKE_COMMAND} -E env
    LOCPATH=${CMAKE_CURRENT_BINARY_DIR}/no_locales ${expect} "needs the en_US.UTF-8 locale"
    $<TARGET_FILE:mbfuse_tin2poly> --in ${buildings}/TallBuilding.ifc --out ${runs}/no_locale.cao)
  set_tests_properties(tools.mbfuse_tin2poly.ifc_without_locale PROPERTIES LABELS unit)
  add_test(NAME tools.mbfuse_tin2poly.unknown_kind COMMAND ${expect} "unknown element kind 'stairs'"
    $<TARGET_FILE:mbfuse_tin2poly> --in ${buildings}/TallBuilding.ifc --out ${runs}/kinds.cao
    --track wall,stairs)
  set_tests_properties(tools.mbfuse_tin2poly.unknown_kind PROPERTIES LABELS unit)
  add_test(NAME tools.mbfuse_gen.building COMMAND mbfuse_gen --building ${buildings}/TallBuilding.ifc
    --frames 5 --out ${runs}/tall_walk --quiet)
  set_tests_properties(tools.mbfuse_gen.building PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "walkthrough: 5 frames" FIXTURES_SETUP tall_walk)
  # Tried as a new user would: the walk run as it comes, with the default --init points (before,
  # "door.init: no such file"; now its own building.init and building.2d.txt).
  add_test(NAME tools.mbfuse_run.walk_default_init COMMAND mbfuse_run --sequence ${runs}/tall_walk
    --mode smoothing --out ${runs}/tall_walk_run --quiet)
  set_tests_properties(tools.mbfuse_run.walk_default_init PROPERTIES FIXTURES_REQUIRED tall_walk
    LABELS unit PASS_REGULAR_EXPRESSION "availability 1.000")
  # That walk as a recording of the building, with no mesh or model of its own: mbfuse_bench
  # tracks it against the IFC file, draws its storeys in the floor plan and its surfaces in the
  # viewer (browser.viewer.ifc).
  add_test(NAME tools.mbfuse_bench.ifc_model COMMAND ${CMAKE_COMMAND}
    -DWALK=${runs}/tall_walk -DRECORDING=${runs}/tall_recording -DOUT=${runs}/ifc_bench
    "-DCOMMAND=$<TARGET_FILE:mbfuse_bench>;--sequences;${runs}/tall_recording;--modes;smoothing;--init;groundtruth;--model;${buildings}/TallBuilding.ifc;--out;${runs}/ifc_bench"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_without_model.cmake)
  set_tests_properties(tools.mbfuse_bench.ifc_model PROPERTIES FIXTURES_REQUIRED tall_walk
    FIXTURES_SETUP ifc_bench LABELS unit)
  add_test(NAME tools.mbfuse_gen.nothing_to_render COMMAND ${expect} "give --scenario NAME or --building FILE"
    $<TARGET_FILE:mbfuse_gen> --out ${runs}/nothing)
  add_test(NAME tools.mbfuse_gen.roof_storey COMMAND ${expect} "storey 4: no free floor"
    $<TARGET_FILE:mbfuse_gen> --building ${buildings}/TallBuilding.ifc --storey 4 --out ${runs}/roof)
  set_tests_properties(tools.mbfuse_gen.nothing_to_render tools.mbfuse_gen.roof_storey PROPERTIES
    LABELS unit)
  add_test(NAME tools.mbfuse_run.mesh_model COMMAND mbfuse_run --sequence ${seq}
    --model ${seq}/model/building.ply --mode smoothing --out ${runs}/mesh_model --quiet)
  set_tests_properties(tools.mbfuse_run.mesh_model PROPERTIES FIXTURES_REQUIRED smoke_sequence
    LABELS slow PASS_REGULAR_EXPRESSION "availability 1.000")
  add_test(NAME tools.mbfuse_run.no_device COMMAND ${expect} "OpenNI2"
    $<TARGET_FILE:mbfuse_run> --sequence openni2:// --out ${CMAKE_CURRENT_BINARY_DIR}/device_run --quiet)
  set_tests_properties(tools.mbfuse_run.no_device PROPERTIES LABELS unit)
endif()

# The results viewer in a real browser: Debian's Chromium, driven by puppeteer-core (installed into
# tests/browser/node_modules by scripts/install_dependencies.sh). Screenshots go to
# <build>/tests/tools/browser/.
if(MBFUSE_BUILD_TOOLS AND MBFUSE_BUILD_FRONTENDS)
  find_program(MBFUSE_NODE node)
  find_program(MBFUSE_CHROMIUM chromium)
  set(browser_dir ${PROJECT_SOURCE_DIR}/tests/browser)
  set(shots ${CMAKE_CURRENT_BINARY_DIR}/browser)
  file(MAKE_DIRECTORY ${shots})
  if(MBFUSE_NODE AND MBFUSE_CHROMIUM AND EXISTS ${browser_dir}/node_modules/puppeteer-core)
    add_test(NAME browser.viewer.run COMMAND ${MBFUSE_NODE} ${browser_dir}/viewer_test.mjs
      ${runs}/run/viewer/index.html ${shots}/run.png --trajectories 2 --cloud --overlays --mesh)
    add_test(NAME browser.viewer.bench COMMAND ${MBFUSE_NODE} ${browser_dir}/viewer_test.mjs
      ${runs}/bench/smoke_sequence/viewer/index.html ${shots}/bench.png --trajectories 3)
    # An IFC building's surfaces, drawn for a sequence that has no mesh of its own.
    add_test(NAME browser.viewer.ifc COMMAND ${MBFUSE_NODE} ${browser_dir}/viewer_test.mjs
      ${runs}/ifc_bench/tall_recording/viewer/index.html ${shots}/ifc.png --trajectories 2 --mesh)
    set_tests_properties(browser.viewer.ifc PROPERTIES FIXTURES_REQUIRED ifc_bench LABELS browser
      ENVIRONMENT MBFUSE_CHROMIUM=${MBFUSE_CHROMIUM})
    set_tests_properties(browser.viewer.run PROPERTIES FIXTURES_REQUIRED "smoke_sequence;smoke_run"
      LABELS browser ENVIRONMENT MBFUSE_CHROMIUM=${MBFUSE_CHROMIUM})
    set_tests_properties(browser.viewer.bench PROPERTIES
      FIXTURES_REQUIRED "smoke_sequence;smoke_bench" LABELS browser
      ENVIRONMENT MBFUSE_CHROMIUM=${MBFUSE_CHROMIUM})
  else()
    # Never skipped silently: without the browser or the driver the test says so and fails.
    message(WARNING "browser tests need node, chromium and tests/browser/node_modules "
                    "(scripts/install_dependencies.sh installs them)")
    add_test(NAME browser.viewer.missing COMMAND ${CMAKE_COMMAND} -E echo
      "browser tests need node, chromium and tests/browser/node_modules: run scripts/install_dependencies.sh")
    set_tests_properties(browser.viewer.missing PROPERTIES LABELS browser WILL_FAIL TRUE)
  endif()
endif()

# mbfuse_run killed (SIGKILL) and interrupted (SIGINT) in the middle of a 60-frame sequence.
if(MBFUSE_BUILD_TOOLS AND MBFUSE_BUILD_FRONTENDS)
  set(stop_seq ${CMAKE_CURRENT_BINARY_DIR}/stop_sequence)
  add_test(NAME tools.stop.generate COMMAND mbfuse_gen --scenario door_sweep --frames 60 --out ${stop_seq} --quiet)
  set_tests_properties(tools.stop.generate PROPERTIES FIXTURES_SETUP stop_sequence LABELS slow)
  # mbfuse_run's command line reaches every declared option (docs/executables.md, "Every option").
  add_executable(cli_options_test cli_options_test.cc)
  target_link_libraries(cli_options_test PRIVATE mbfuse_testing mbfuse::runner mbfuse::common)
  target_include_directories(cli_options_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(cli_options_test PRIVATE MBFUSE_RUN="$<TARGET_FILE:mbfuse_run>")
  add_dependencies(cli_options_test mbfuse_run)
  mbfuse_set_warnings(cli_options_test)
  gtest_discover_tests(cli_options_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
  add_executable(run_stop_test run_stop_test.cc)
  target_link_libraries(run_stop_test PRIVATE mbfuse_testing mbfuse::common nlohmann_json::nlohmann_json)
  target_compile_definitions(run_stop_test PRIVATE MBFUSE_RUN="$<TARGET_FILE:mbfuse_run>"
    MBFUSE_STOP_SEQUENCE="${stop_seq}")
  add_dependencies(run_stop_test mbfuse_run)
  mbfuse_set_warnings(run_stop_test)
  gtest_discover_tests(run_stop_test DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS slow FIXTURES_REQUIRED stop_sequence)
endif()
