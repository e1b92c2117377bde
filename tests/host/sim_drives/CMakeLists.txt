# Simulated drives (`sonoservo sim drives`): pure logic on a simulated clock, and the real
# process spoken to over its pty and control socket.
sonoservo_test(test_sim_drives
  test_sdo_server.cpp
  test_cia402_drive.cpp
  test_slcan_adapter.cpp)
target_link_libraries(test_sim_drives PRIVATE sonoservo_sim_drives)
target_compile_definitions(test_sim_drives PRIVATE
  SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")

# Spawns the real `sonoservo sim drives` and speaks SLCAN to its pty.
sonoservo_test(test_sim_drives_process test_sim_drives_process.cpp)
target_link_libraries(test_sim_drives_process PRIVATE sonoservo_host sonoservo_sim_drives)
target_compile_definitions(test_sim_drives_process PRIVATE
  SONOSERVO_HOST_BIN="$<TARGET_FILE:sonoservo>"
  SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")
add_dependencies(test_sim_drives_process sonoservo)
if(TARGET sonoservo_sim_modbus)
  target_compile_definitions(test_sim_drives_process PRIVATE SONOSERVO_HAVE_SIM_MODBUS=1)
endif()
