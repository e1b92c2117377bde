find_package(Threads REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

add_library(sonoservo_can_io STATIC
  slcan_transport.cpp
  socketcan_transport.cpp
  gs_usb_transport.cpp
  candump_log_transport.cpp
  make_transport.cpp)
target_link_libraries(sonoservo_can_io PUBLIC sonoservo_can sonoservo_protocol_io
                      PRIVATE PkgConfig::LIBUSB Threads::Threads sonoservo_flags)
