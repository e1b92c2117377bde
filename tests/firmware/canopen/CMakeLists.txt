# CANopen master: CiA 301/402 codecs, the SDO client, the start-up sequence and the cyclic
# master against scripted in-memory drives (scripted_drive.hpp; test-only, minimal).
add_library(sonoservo_canopen_testrig STATIC scripted_drive.cpp test_world.cpp)
target_include_directories(sonoservo_canopen_testrig PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sonoservo_canopen_testrig PUBLIC sonoservo_canopen
                      PRIVATE sonoservo_test_flags)

sonoservo_test(test_canopen
  test_cia301.cpp
  test_cia402.cpp
  test_sdo_client.cpp
  test_pdo_config.cpp
  test_canopen_bus.cpp
  test_canopen_faults.cpp
  test_canopen_homing.cpp)
target_link_libraries(test_canopen PRIVATE sonoservo_canopen_testrig)

# Interposes the allocator, so not with sanitizers (they do the same).
if(NOT SONOSERVO_SANITIZE)
  sonoservo_test(test_canopen_alloc test_canopen_alloc.cpp)
  target_link_libraries(test_canopen_alloc PRIVATE sonoservo_canopen_testrig
                        sonoservo_alloc_counter)
endif()
