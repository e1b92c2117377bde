# `sonoservo sim drives`: simulated CANopen CiA 402 drives on the board's plant.
# sonoservo_sim_drives is pure logic (object dictionary, SDO server, CiA 402 drive, the drive
# network, the adapter side of SLCAN, fault commands); sonoservo_sim_drives_io is the OS shell
# (pty, control socket, the 1 kHz event loop).
add_library(sonoservo_sim_drives STATIC
  object_dictionary.cpp
  sdo_server.cpp
  cia402_state.cpp
  drive_objects.cpp
  cia402_drive.cpp
  cia402_motion.cpp
  drive_network.cpp
  slcan_adapter.cpp
  fault_command.cpp)
target_include_directories(sonoservo_sim_drives PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_sim_drives PUBLIC sonoservo_sim sonoservo_board sonoservo_can
                      PRIVATE sonoservo_flags)
# canopen/cob_id.hpp is header-only: its folder is firmware/src, on sonoservo_can's include path.

add_library(sonoservo_sim_drives_io STATIC
  io/pty_link.cpp
  io/control_socket.cpp
  io/canopen_server.cpp
  io/serve_util.cpp)
target_include_directories(sonoservo_sim_drives_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_sim_drives_io PUBLIC sonoservo_sim_drives PRIVATE sonoservo_protocol_io
                      sonoservo_flags)
