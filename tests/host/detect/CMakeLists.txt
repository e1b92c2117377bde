# Instrument detection (host/src/detect) on synthetic volumes from sim_us, fixed seeds; real PLUS
# volumes when ../shared is present (skipped otherwise).
sonoservo_test(test_detect
  detect_test_util.cpp
  test_candidates.cpp
  test_detector.cpp
  test_pose_filter.cpp
  test_stages.cpp)
target_link_libraries(test_detect PRIVATE sonoservo_detect sonoservo_sim_us sonoservo_volume
                      sonoservo_tracking)
target_compile_definitions(test_detect PRIVATE
  SONOSERVO_PLUS_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data/plus")

# Interposes the allocator, so not with sanitizers (they do the same).
if(NOT SONOSERVO_SANITIZE)
  sonoservo_test(test_detect_alloc detect_test_util.cpp test_detect_alloc.cpp)
  target_link_libraries(test_detect_alloc PRIVATE sonoservo_detect sonoservo_sim_us
                        sonoservo_alloc_counter)
endif()
