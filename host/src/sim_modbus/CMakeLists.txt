# Simulated Modbus drives for `sonoservo sim drives --protocol modbus` (docs/buses.md): a
# libmodbus TCP server on loopback with one unit per joint and the board's simulated plant.
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
find_package(Threads REQUIRED)
add_library(sonoservo_sim_modbus STATIC modbus_sim_drives.cpp sim_drive_units.cpp)
target_include_directories(sonoservo_sim_modbus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_sim_modbus PUBLIC sonoservo_board sonoservo_modbus sonoservo_sim
                      PRIVATE PkgConfig::MODBUS Threads::Threads sonoservo_flags)
