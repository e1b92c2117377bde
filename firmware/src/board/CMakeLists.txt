# Board descriptions: the Board struct (header-only), its YAML loader and the start-up checks
# that need the kinematics (start-up code).
add_library(sonoservo_board STATIC board_loader.cpp board_bus.cpp board_checks.cpp)
target_include_directories(sonoservo_board PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_board PUBLIC Eigen3::Eigen sonoservo_kinematics sonoservo_motion
                      PRIVATE yaml-cpp sonoservo_flags)
