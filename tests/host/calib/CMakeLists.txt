# Calibration math (host/src/calib): ground truth from synthetic data with fixed seeds; the PLUS
# samples in ../shared/data/plus/ where present (skipped with a message where absent).
sonoservo_test(test_calib_frames test_rigid.cpp test_frame_graph.cpp test_frame_yaml.cpp
               test_plus_config.cpp)
target_link_libraries(test_calib_frames PRIVATE sonoservo_calib_frames)
target_compile_definitions(test_calib_frames PRIVATE
  SONOSERVO_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

sonoservo_test(test_calib_points test_registration.cpp test_pivot.cpp test_port.cpp test_ept.cpp)
target_link_libraries(test_calib_points PRIVATE sonoservo_calib_points)

sonoservo_test(test_calib_handeye test_hand_eye.cpp test_robot_world.cpp test_mock_probe.cpp)
target_link_libraries(test_calib_handeye PRIVATE sonoservo_calib_handeye)

sonoservo_test(test_calib_us test_us_pointer.cpp test_error_budget.cpp)
target_link_libraries(test_calib_us PRIVATE sonoservo_calib_us)
