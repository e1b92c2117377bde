# Board descriptions: the Board struct (header-only) and its YAML loader (start-up code).
add_library(sonoservo_board STATIC board_loader.cpp)
target_include_directories(sonoservo_board PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_board PUBLIC Eigen3::Eigen PRIVATE yaml-cpp sonoservo_flags)
