# Modbus drives (docs/buses.md): the pure register map and handoff, and ModbusBus against the
# simulated Modbus drives (a real libmodbus server on loopback).
sonoservo_test(test_modbus test_drive_register_map.cpp test_latest_value.cpp)
target_link_libraries(test_modbus PRIVATE sonoservo_modbus)

sonoservo_test(test_modbus_io test_modbus_bus.cpp test_modbus_bus_faults.cpp
  test_modbus_bus_rtu.cpp)
# libmodbus directly: the RTU test runs a single-unit libmodbus server on a pty.
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
target_link_libraries(test_modbus_io PRIVATE sonoservo_modbus_io sonoservo_sim_modbus
                      sonoservo_board PkgConfig::MODBUS)
target_compile_definitions(test_modbus_io PRIVATE
  SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")

# Loopback round time of 3 joints (median and max of a few hundred rounds); prints figures.
add_executable(modbus_round_time modbus_round_time.cpp)
target_link_libraries(modbus_round_time PRIVATE sonoservo_modbus_io sonoservo_sim_modbus
                      sonoservo_board sonoservo_test_flags)
target_compile_definitions(modbus_round_time PRIVATE
  SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")
add_test(NAME modbus.round_time_smoke COMMAND modbus_round_time 100)
set_tests_properties(modbus.round_time_smoke PROPERTIES TIMEOUT 60)

# Interposes the allocator, so not with sanitizers (they do the same).
if(NOT SONOSERVO_SANITIZE)
  sonoservo_test(test_modbus_alloc test_modbus_alloc.cpp)
  target_link_libraries(test_modbus_alloc PRIVATE sonoservo_modbus_io sonoservo_sim_modbus
                        sonoservo_board sonoservo_alloc_counter)
  target_compile_definitions(test_modbus_alloc PRIVATE
    SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")
endif()
