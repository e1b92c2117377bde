sonoservo_test(test_board test_board_loader.cpp test_board_bus.cpp test_board_startup.cpp
  test_sim_joints.cpp)
target_link_libraries(test_board PRIVATE sonoservo_board sonoservo_sim)
target_compile_definitions(test_board PRIVATE SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")
