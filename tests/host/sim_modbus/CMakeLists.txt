# Simulated Modbus drives (docs/buses.md): register semantics through a plain libmodbus client.
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
sonoservo_test(test_sim_modbus test_modbus_sim_drives.cpp)
target_link_libraries(test_sim_modbus PRIVATE sonoservo_sim_modbus sonoservo_board
                      PkgConfig::MODBUS)
target_compile_definitions(test_sim_modbus PRIVATE
  SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")
