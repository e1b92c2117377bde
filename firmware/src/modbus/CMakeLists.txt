# Modbus drives (docs/buses.md). sonoservo_modbus is pure logic (no OS or libmodbus headers):
# the drive register map, word orders, unit conversion, exception texts, the latest-value
# handoff and round statistics. sonoservo_modbus_io is the shell: libmodbus TCP/RTU and the
# I/O worker thread behind the JointBus.
add_library(sonoservo_modbus STATIC
  drive_register_map.cpp
  modbus_endpoint.cpp
  round_stats.cpp)
target_include_directories(sonoservo_modbus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_modbus PUBLIC Eigen3::Eigen PRIVATE sonoservo_flags)

pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
find_package(Threads REQUIRED)
add_library(sonoservo_modbus_io STATIC io/modbus_link.cpp io/modbus_bus.cpp
  io/modbus_worker.cpp)
target_link_libraries(sonoservo_modbus_io PUBLIC sonoservo_modbus sonoservo_protocol sonoservo_protocol_io
                      PRIVATE PkgConfig::MODBUS Threads::Threads sonoservo_flags)
