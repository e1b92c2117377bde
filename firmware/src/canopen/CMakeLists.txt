# CANopen master (CiA 301 + CiA 402) over the CanTransport interface: pure logic, no OS headers;
# time is an argument (BusClock at start-up). docs/buses.md describes the PDO layouts.
add_library(sonoservo_canopen STATIC
  cia301.cpp
  cia402.cpp
  sdo_client.cpp
  pdo_config.cpp
  canopen_master.cpp
  canopen_master_cycle.cpp
  canopen_bus.cpp)
target_include_directories(sonoservo_canopen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_canopen PUBLIC sonoservo_board sonoservo_protocol
                      PRIVATE sonoservo_flags)
