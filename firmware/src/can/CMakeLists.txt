# CAN transports of the controller (docs/buses.md). sonoservo_can is pure logic (no OS headers):
# the frame, the SLCAN and gs_usb codecs, error-frame classification, candump lines, transport
# spec strings. sonoservo_can_io is the OS shell: SocketCAN, SLCAN on a tty, gs_usb over libusb,
# and the candump-logging decorator.
add_library(sonoservo_can STATIC
  slcan_codec.cpp
  gs_usb_codec.cpp
  can_error.cpp
  candump_format.cpp
  transport_spec.cpp)
target_include_directories(sonoservo_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_can PRIVATE sonoservo_flags)

if(NOT SONOSERVO_FUZZ)
  add_subdirectory(io)
endif()
