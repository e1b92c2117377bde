find_package(GTest REQUIRED)
find_package(benchmark QUIET)

# Test support shared by the suites (deterministic randomness, golden vector reader).
add_library(sonoservo_testsupport STATIC support/test_random.cpp support/golden.cpp)
target_include_directories(sonoservo_testsupport PUBLIC support)
target_link_libraries(sonoservo_testsupport PUBLIC sonoservo_protocol PRIVATE sonoservo_test_flags)
target_compile_definitions(sonoservo_testsupport PUBLIC
  SONOSERVO_VECTORS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/vectors")

# Counts one thread's allocator calls (interposes malloc/new): linked into the tests that prove a
# path allocates nothing. Not with sanitizers, which interpose the allocator themselves.
if(NOT SONOSERVO_SANITIZE)
  add_library(sonoservo_alloc_counter OBJECT support/alloc_counter.cpp)
  target_include_directories(sonoservo_alloc_counter PUBLIC support)
  target_link_libraries(sonoservo_alloc_counter PRIVATE sonoservo_test_flags)
endif()

function(sonoservo_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE sonoservo_testsupport GTest::gtest_main sonoservo_test_flags)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
endfunction()

include(GoogleTest)

sonoservo_test(test_protocol
  protocol/test_wire.cpp
  protocol/test_quat.cpp
  protocol/test_messages.cpp
  protocol/test_frame.cpp
  protocol/test_replay_window.cpp
  protocol/test_endpoint.cpp
  protocol/test_malformed.cpp
  protocol/test_roundtrip.cpp
  protocol/test_stream.cpp
  protocol/test_golden.cpp)

add_executable(make_golden_vectors vectors/make_golden_vectors.cpp)
target_link_libraries(make_golden_vectors PRIVATE sonoservo_testsupport sonoservo_test_flags)

sonoservo_test(test_protocol_io
  protocol/io/test_keyfile.cpp
  protocol/io/test_udp.cpp
  protocol/io/test_stream_transports.cpp)
target_link_libraries(test_protocol_io PRIVATE sonoservo_protocol_io util)

sonoservo_test(test_firmware
  firmware/test_golden_controller.cpp
  firmware/test_period_stats.cpp
  firmware/test_mode_machine.cpp
  firmware/test_controller_link.cpp)
target_link_libraries(test_firmware PRIVATE sonoservo_fw)
target_compile_definitions(test_firmware PRIVATE SONOSERVO_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")

# Interposes the allocator, so not with sanitizers (they do the same).
if(NOT SONOSERVO_SANITIZE)
  sonoservo_test(test_firmware_rt firmware/test_rt_alloc.cpp)
  target_link_libraries(test_firmware_rt PRIVATE sonoservo_fw sonoservo_alloc_counter)
  target_compile_definitions(test_firmware_rt PRIVATE
    SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")
endif()

sonoservo_test(test_host host/test_golden_host.cpp host/test_host_link.cpp
  host/test_accuracy_stats.cpp)
target_link_libraries(test_host PRIVATE sonoservo_host)

sonoservo_test(test_safety firmware/test_supervisor.cpp)
target_link_libraries(test_safety PRIVATE sonoservo_safety)

sonoservo_test(test_control firmware/test_joint_controller.cpp
  firmware/test_joint_controller_homing.cpp
  firmware/test_joint_controller_path.cpp
  firmware/test_joint_controller_stall.cpp)
target_link_libraries(test_control PRIVATE sonoservo_control sonoservo_board)
target_compile_definitions(test_control PRIVATE SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")

# Controller modules, each with its own test executable.
foreach(module motion kinematics board telemetry inputs can canopen modbus)
  # SONOSERVO_SKIP_MODULES: a developer's list of modules to leave out of a build.
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/${module}/CMakeLists.txt
     AND NOT module IN_LIST SONOSERVO_SKIP_MODULES)
    add_subdirectory(firmware/${module})
  endif()
endforeach()

# Host modules, each with its own test executable.
foreach(module volume tracking sim_us detect sim_drives sim_modbus calib igtl world)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/host/${module}/CMakeLists.txt
     AND NOT module IN_LIST SONOSERVO_SKIP_MODULES)
    add_subdirectory(host/${module})
  endif()
endforeach()

# Cross-process tests: the real executables talking over loopback UDP.
add_test(NAME integration.demo_closed_loop
  COMMAND $<TARGET_FILE:sonoservo> demo --ctl $<TARGET_FILE:sonoservo-ctl>)
set_tests_properties(integration.demo_closed_loop PROPERTIES TIMEOUT 60)
add_test(NAME integration.cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/cli_test.sh
          $<TARGET_FILE:sonoservo> $<TARGET_FILE:sonoservo-ctl>)
set_tests_properties(integration.cli PROPERTIES TIMEOUT 60)
add_test(NAME integration.inputs
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/inputs_test.sh
          $<TARGET_FILE:sonoservo> $<TARGET_FILE:sonoservo-ctl> ${PROJECT_SOURCE_DIR}/boards)
set_tests_properties(integration.inputs PROPERTIES TIMEOUT 90)
# Tracking accuracy on synthetic volumes: a short run, and refused options (exit 2, named).
add_test(NAME integration.track_accuracy
  COMMAND $<TARGET_FILE:sonoservo> track accuracy --trials 12 --frames-per-segment 6 --quiet
          --jobs 2 --noise 0.5,1)
set_tests_properties(integration.track_accuracy PROPERTIES TIMEOUT 60)
add_test(NAME integration.track_accuracy_options
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/track_accuracy_test.sh
          $<TARGET_FILE:sonoservo>)
set_tests_properties(integration.track_accuracy_options PROPERTIES TIMEOUT 60)
# `track file` on a synthetic sequence against its truth; unreadable files and refused options.
add_test(NAME integration.track_file
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/track_file_test.sh $<TARGET_FILE:sonoservo>)
set_tests_properties(integration.track_file PROPERTIES TIMEOUT 60)

# `sonoservo console` against a real controller: scripted menu commands, the interactive
# any-key stop over a pty, refusals and faults as sentences.
add_test(NAME integration.console
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/console_test.sh
          $<TARGET_FILE:sonoservo> $<TARGET_FILE:sonoservo-ctl> ${PROJECT_SOURCE_DIR}/boards)
set_tests_properties(integration.console PROPERTIES TIMEOUT 90)

# `sonoservo sim world` + `sonoservo track live`: three processes (controller, simulated scanner
# over OpenIGTLink, tracker) servo to image targets; the tracker killed mid-motion leaves the
# controller's watchdogs to hold, then stop.
# A 3D Slicer stand-in made only of the OpenIGTLink library's classes: sends a POINT target to
# `track live --igtl-listen` and counts the instrument TRANSFORMs that come back.
add_executable(igtl_slicer_peer integration/igtl_slicer_peer.cpp)
target_link_libraries(igtl_slicer_peer PRIVATE sonoservo::OpenIGTLink sonoservo_test_flags)
add_test(NAME integration.track_live
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/track_live_test.sh
          $<TARGET_FILE:sonoservo> $<TARGET_FILE:sonoservo-ctl> $<TARGET_FILE:igtl_slicer_peer>)
set_tests_properties(integration.track_live PROPERTIES TIMEOUT 150 RUN_SERIAL TRUE)
# `sonoservo experiment table1 --real-time --quick`: the experiment across the real processes in
# wall-clock time (two locations, short windows), statistics from the truth log.
add_test(NAME integration.experiment_realtime
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/experiment_realtime_test.sh
          $<TARGET_FILE:sonoservo> $<TARGET_FILE:sonoservo-ctl>)
set_tests_properties(integration.experiment_realtime PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)

# The joint buses across processes: the demo over CANopen (SLCAN pty) and Modbus TCP, then every
# injected fault of `sonoservo sim drives` against the controller's documented reaction.
add_test(NAME integration.bus_demo
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/bus_demo_test.sh
          $<TARGET_FILE:sonoservo> $<TARGET_FILE:sonoservo-ctl> ${PROJECT_SOURCE_DIR}/boards)
# Run alone: the simulated drives are an ordinary process, and starved by the rest of a parallel
# suite its late TPDOs would be the controller's following errors (what a real drive never does).
set_tests_properties(integration.bus_demo PROPERTIES TIMEOUT 150 RUN_SERIAL TRUE)
add_executable(test_bus_faults integration/test_bus_faults.cpp)
target_link_libraries(test_bus_faults PRIVATE sonoservo_testsupport GTest::gtest_main
                      sonoservo_test_flags sonoservo_host)
gtest_discover_tests(test_bus_faults DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
target_compile_definitions(test_bus_faults PRIVATE
  SONOSERVO_HOST_BIN="$<TARGET_FILE:sonoservo>" SONOSERVO_CTL_BIN="$<TARGET_FILE:sonoservo-ctl>"
  SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")
add_dependencies(test_bus_faults sonoservo sonoservo-ctl)

if(benchmark_FOUND)
  add_executable(bench_protocol bench/bench_protocol.cpp)
  target_link_libraries(bench_protocol PRIVATE sonoservo_protocol_io benchmark::benchmark
                        sonoservo_test_flags)
  add_executable(bench_controller bench/bench_controller.cpp)
  target_link_libraries(bench_controller PRIVATE sonoservo_control sonoservo_board
                        sonoservo_test_flags)
  target_compile_definitions(bench_controller PRIVATE
    SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")
  add_test(NAME bench.controller_smoke COMMAND bench_controller 500)
  add_executable(bench_loop bench/bench_loop.cpp)
  target_link_libraries(bench_loop PRIVATE sonoservo_fw sonoservo_test_flags)
  target_compile_definitions(bench_loop PRIVATE SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")
  add_executable(bench_flood bench/bench_flood.cpp)
  target_link_libraries(bench_flood PRIVATE sonoservo_fw sonoservo_test_flags)
  target_compile_definitions(bench_flood PRIVATE
    SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")
  add_test(NAME bench.flood_smoke COMMAND bench_flood --smoke)
  set_tests_properties(bench.flood_smoke PROPERTIES TIMEOUT 60)
  # Smoke run in the test suite so the bench keeps working; figures come from running it alone.
  add_test(NAME bench.protocol_smoke COMMAND bench_protocol --smoke)
  set_tests_properties(bench.protocol_smoke PROPERTIES TIMEOUT 120)
  # Tracking pipeline vs a read-only pass over the volume; fails if detect() allocates.
  add_executable(bench_tracking bench/bench_tracking.cpp)
  target_link_libraries(bench_tracking PRIVATE sonoservo_host sonoservo_detect sonoservo_sim_us
                        benchmark::benchmark sonoservo_test_flags)
  if(NOT SONOSERVO_SANITIZE)
    target_link_libraries(bench_tracking PRIVATE sonoservo_alloc_counter)
    target_compile_definitions(bench_tracking PRIVATE SONOSERVO_ALLOC_COUNTER=1)
  endif()
  # CAN bus load and the SLCAN round trip against the simulated drives' process.
  add_executable(bench_can bench/bench_can.cpp)
  target_link_libraries(bench_can PRIVATE sonoservo_canopen sonoservo_can_io sonoservo_host
                        sonoservo_test_flags)
  target_compile_definitions(bench_can PRIVATE SONOSERVO_HOST_BIN="$<TARGET_FILE:sonoservo>"
                             SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")
  add_dependencies(bench_can sonoservo)
  add_test(NAME bench.can_smoke COMMAND bench_can --smoke)
  set_tests_properties(bench.can_smoke PROPERTIES TIMEOUT 60 RUN_SERIAL TRUE)
  add_test(NAME bench.tracking_smoke COMMAND bench_tracking --smoke)
  set_tests_properties(bench.tracking_smoke PROPERTIES TIMEOUT 120)
endif()

# `sonoservo calib` (host/src/cli/calib_*): file handling and each subcommand end to end on
# synthetic files; the PLUS samples where ../shared is present.
if(TARGET sonoservo_calib)
  sonoservo_test(test_calib_cli host/cli/test_calib_io.cpp host/cli/test_calib_commands.cpp)
  target_link_libraries(test_calib_cli PRIVATE sonoservo_host sonoservo_calib)
  target_compile_definitions(test_calib_cli PRIVATE
    SONOSERVO_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  # The accuracy table of docs/calibration.md; the suite runs it with the targets required.
  add_executable(calib_accuracy bench/calib_accuracy.cpp)
  target_link_libraries(calib_accuracy PRIVATE sonoservo_calib sonoservo_test_flags)
  add_test(NAME calib.accuracy_targets COMMAND calib_accuracy --trials 200 --require-targets)
  set_tests_properties(calib.accuracy_targets PROPERTIES TIMEOUT 300)
endif()

# `sonoservo console` (host/src/cli/console_*): menu grammar, sentences, accuracy statistics;
# and the host threads' bounded queue (cli/bounded_queue.hpp).
sonoservo_test(test_console host/cli/test_console.cpp host/cli/test_bounded_queue.cpp
  host/cli/test_track_follow_summary.cpp)
target_link_libraries(test_console PRIVATE sonoservo_host)

# The simulation-truth shared-memory file (protocol_io/sim_truth.hpp), and the real controller
# publishing its simulated plant through it (--sim-truth).
sonoservo_test(test_sim_truth protocol/io/test_sim_truth.cpp)
target_link_libraries(test_sim_truth PRIVATE sonoservo_protocol_io)
target_compile_definitions(test_sim_truth PRIVATE SONOSERVO_CTL_BIN="$<TARGET_FILE:sonoservo-ctl>"
  SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")
add_dependencies(test_sim_truth sonoservo-ctl)

# Report plots (host/src/report): SVG structure, skipped points, escaping.
sonoservo_test(test_report host/report/test_svg_plot.cpp)
target_link_libraries(test_report PRIVATE sonoservo_host)

# `sonoservo sim world --scene following` + `sonoservo track follow`: probe following across
# processes (controller on the simulated 5-DOF arm, simulated optical tracker over OpenIGTLink,
# follower); the marker occluded for 3 s must leave the robot holding.
add_test(NAME integration.track_follow
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/track_follow_test.sh
          $<TARGET_FILE:sonoservo> $<TARGET_FILE:sonoservo-ctl>)
set_tests_properties(integration.track_follow PROPERTIES TIMEOUT 150 RUN_SERIAL TRUE)
