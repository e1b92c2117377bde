# sonoservo: host-side command line. sonoservo_host holds the link and the commands so tests can
# call them; main.cpp only parses the command line.
add_library(sonoservo_host STATIC
  src/link/host_link.cpp
  src/cli/keygen.cpp
  src/cli/demo.cpp
  src/cli/session_client.cpp
  src/cli/spawn.cpp
  src/sim/ft_sim.cpp
  src/cli/sim_volume.cpp
  src/cli/accuracy_stats.cpp
  src/cli/accuracy_plan.cpp
  src/cli/accuracy_report.cpp
  src/cli/track_accuracy.cpp
  src/cli/track_file.cpp
  src/cli/sim_drives.cpp
  src/cli/calib_io.cpp
  src/cli/calib_output.cpp
  src/cli/calib_cmd.cpp
  src/cli/calib_points_cmd.cpp
  src/cli/calib_handeye_cmd.cpp
  src/cli/calib_us_cmd.cpp
  src/cli/console.cpp
  src/cli/console_accuracy.cpp
  src/cli/console_accuracy_run.cpp
  src/cli/console_session.cpp
  src/cli/console_text.cpp
  src/cli/console_tty.cpp)
target_include_directories(sonoservo_host PUBLIC src)
# Threads: `track accuracy --jobs`.
find_package(Threads REQUIRED)
# sonoservo_inputs: the pure RDT codec the simulated Net F/T sensor (src/sim/) encodes with.
target_link_libraries(sonoservo_host PUBLIC sonoservo_protocol_io sonoservo_inputs
                      sonoservo_sim_us sonoservo_volume sonoservo_tracking sonoservo_detect
                      Threads::Threads PRIVATE sonoservo_flags)

add_executable(sonoservo src/main.cpp)
target_link_libraries(sonoservo PRIVATE sonoservo_host CLI11::CLI11 sonoservo_flags)

# Host modules with their own CMakeLists (volume I/O, ...).
foreach(module volume tracking sim_us detect sim_drives sim_modbus calib igtl world)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${module}/CMakeLists.txt
     AND NOT module IN_LIST SONOSERVO_SKIP_MODULES)
    add_subdirectory(src/${module})
  endif()
endforeach()

# `calib`: the calibration math (src/calib/); its subcommands register with CLI11 and read the
# chain-error YAML with yaml-cpp.
target_link_libraries(sonoservo_host PRIVATE sonoservo_calib CLI11::CLI11 yaml-cpp)

# `sim drives`: the CANopen simulator (src/sim_drives/) and, where it builds, the Modbus one.
target_link_libraries(sonoservo_host PRIVATE sonoservo_sim_drives_io)
set_property(SOURCE src/cli/sim_drives.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             SONOSERVO_DEFAULT_BOARD="${PROJECT_SOURCE_DIR}/boards/sim3.yaml")
if(TARGET sonoservo_sim_modbus)
  target_link_libraries(sonoservo_host PRIVATE sonoservo_sim_modbus)
  set_property(SOURCE src/cli/sim_drives.cpp APPEND PROPERTY COMPILE_DEFINITIONS
               SONOSERVO_HAVE_SIM_MODBUS=1)
endif()

# `experiment`: the servoing paper's experiments on the lock-step world (src/world/).
target_sources(sonoservo_host PRIVATE src/cli/experiment_cmd.cpp src/report/svg_plot.cpp
               src/cli/track_live.cpp src/cli/sim_world.cpp src/cli/sim_world_following.cpp
               src/cli/track_follow.cpp src/cli/track_follow_cli.cpp
               src/cli/track_follow_summary.cpp
               src/cli/experiment_realtime.cpp
               src/cli/experiment_realtime_run.cpp src/cli/sim_controller.cpp
               src/cli/session_startup.cpp)
target_link_libraries(sonoservo_host PRIVATE sonoservo_world sonoservo_board sonoservo_igtl)
set_property(SOURCE src/cli/experiment_cmd.cpp src/cli/sim_world.cpp src/cli/sim_world_following.cpp
             src/cli/experiment_realtime.cpp src/cli/track_follow.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             SONOSERVO_PORT_BOARD="${PROJECT_SOURCE_DIR}/boards/phantom_premium_1_5.yaml"
             SONOSERVO_ARM_BOARD="${PROJECT_SOURCE_DIR}/boards/arm5.yaml")
