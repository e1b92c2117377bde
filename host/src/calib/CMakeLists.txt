# sonoservo_calib: the pure calibration and registration math (docs/calibration.md): the frame
# graph and its YAML / PLUS CoordinateDefinitions forms, point registration, pivot, port,
# EPT peak, ultrasound pointer and mock-probe calibration, hand-eye AX=XB and AX=YB, the chain
# error budget. Eigen (and yaml-cpp / tinyxml2 for the text forms); no OS headers.
# One library per group so the groups build and test on their own.
add_library(sonoservo_calib_rigid STATIC rigid.cpp text.cpp)
# Users include "calib/registration.hpp".
target_include_directories(sonoservo_calib_rigid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_calib_rigid PUBLIC Eigen3::Eigen PRIVATE sonoservo_flags)

find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
add_library(sonoservo_calib_frames STATIC frame_graph.cpp frame_yaml.cpp plus_config.cpp)
target_link_libraries(sonoservo_calib_frames PUBLIC sonoservo_calib_rigid
                      PRIVATE yaml-cpp PkgConfig::TINYXML2 sonoservo_flags)

add_library(sonoservo_calib_points STATIC registration.cpp pivot.cpp port.cpp ept.cpp)
target_link_libraries(sonoservo_calib_points PUBLIC sonoservo_calib_rigid PRIVATE sonoservo_flags)

add_library(sonoservo_calib_handeye STATIC hand_eye.cpp robot_world.cpp mock_probe.cpp)
target_link_libraries(sonoservo_calib_handeye PUBLIC sonoservo_calib_rigid
                      PRIVATE sonoservo_flags)

add_library(sonoservo_calib_us STATIC us_pointer.cpp error_budget.cpp)
target_link_libraries(sonoservo_calib_us PUBLIC sonoservo_calib_rigid PRIVATE sonoservo_flags)

add_library(sonoservo_calib INTERFACE)
target_link_libraries(sonoservo_calib INTERFACE sonoservo_calib_frames sonoservo_calib_points
                      sonoservo_calib_handeye sonoservo_calib_us)
