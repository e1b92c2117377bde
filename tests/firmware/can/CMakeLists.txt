# CAN transports (docs/buses.md): the pure codecs, and the OS transports over ptys and the
# absent-device paths (no kernel CAN, no USB adapter on a build machine).
sonoservo_test(test_can
  test_slcan_codec.cpp
  test_gs_usb_codec.cpp
  test_can_error.cpp
  test_candump_format.cpp
  test_transport_spec.cpp)
target_link_libraries(test_can PRIVATE sonoservo_can)

sonoservo_test(test_can_io
  test_slcan_transport.cpp
  test_socketcan_gs_usb.cpp
  test_candump_log.cpp)
target_link_libraries(test_can_io PRIVATE sonoservo_can_io util)

# Interposes the allocator, so not with sanitizers (they do the same).
if(NOT SONOSERVO_SANITIZE)
  sonoservo_test(test_can_alloc test_can_alloc.cpp)
  target_link_libraries(test_can_alloc PRIVATE sonoservo_can_io sonoservo_alloc_counter util)
endif()
