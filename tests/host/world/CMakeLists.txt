# The lock-step world (host/src/world): servo policy on its own, then the closed loop of the
# real controller, simulated scanner and tracker on one simulated clock (fixed seeds).
sonoservo_test(test_world test_servo_policy.cpp test_world_geometry.cpp test_lockstep.cpp
               test_hold_stats.cpp test_probe_follow.cpp test_bmode_align.cpp
               test_ept_follow.cpp test_bmode_image.cpp)
target_link_libraries(test_world PRIVATE sonoservo_world sonoservo_board)
target_compile_definitions(test_world PRIVATE
  SONOSERVO_BOARDS_DIR="${PROJECT_SOURCE_DIR}/boards")
