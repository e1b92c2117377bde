# Pure-logic modules of the controller, one library each (no OS headers).
foreach(module motion kinematics board sim safety control telemetry inputs can canopen modbus)
  # SONOSERVO_SKIP_MODULES: a developer's list of modules to leave out of a build.
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${module}/CMakeLists.txt
     AND NOT module IN_LIST SONOSERVO_SKIP_MODULES)
    add_subdirectory(src/${module})
  endif()
endforeach()

# sonoservo-ctl. sonoservo_fw_core is pure logic (no OS headers); sonoservo_fw adds the shells.
add_library(sonoservo_fw_core STATIC
  src/app/period_stats.cpp
  src/app/mode_machine.cpp)
target_include_directories(sonoservo_fw_core PUBLIC src)
target_link_libraries(sonoservo_fw_core PUBLIC sonoservo_protocol PRIVATE sonoservo_flags)

add_library(sonoservo_fw STATIC
  src/link/controller_link.cpp
  src/rt/loop_clock.cpp
  src/rt/rt_setup.cpp
  src/bus/bus_stack.cpp
  src/ctl_loop.cpp
  src/ctl_app.cpp)
target_include_directories(sonoservo_fw PUBLIC src)
target_link_libraries(sonoservo_fw PUBLIC sonoservo_control sonoservo_board sonoservo_protocol_io
                      sonoservo_telemetry_io sonoservo_inputs_io sonoservo_canopen
                      sonoservo_can_io sonoservo_modbus_io PRIVATE sonoservo_flags)

add_executable(sonoservo-ctl src/main.cpp)
target_link_libraries(sonoservo-ctl PRIVATE sonoservo_fw CLI11::CLI11 sonoservo_flags)
target_compile_definitions(sonoservo-ctl PRIVATE
  SONOSERVO_DEFAULT_BOARD="${PROJECT_SOURCE_DIR}/boards/sim3.yaml")
