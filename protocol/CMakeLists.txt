# Pure protocol logic: no OS, socket or bus headers. Depends on the C++ standard library and libsodium.
add_library(sonoservo_protocol STATIC
  src/wire.cpp
  src/quat.cpp
  src/messages.cpp
  src/mac.cpp
  src/frame.cpp
  src/replay_window.cpp
  src/endpoint.cpp
  src/stream.cpp
  src/describe.cpp)
target_include_directories(sonoservo_protocol PUBLIC include)
target_link_libraries(sonoservo_protocol PUBLIC PkgConfig::SODIUM PRIVATE sonoservo_flags)

# Thin OS shell shared by firmware and host: key files and UDP sockets (POSIX).
add_library(sonoservo_protocol_io STATIC
  io/src/errno_text.cpp
  io/src/keyfile.cpp
  io/src/sim_truth.cpp
  io/src/udp.cpp)
target_include_directories(sonoservo_protocol_io PUBLIC io/include)
target_link_libraries(sonoservo_protocol_io PUBLIC sonoservo_protocol PRIVATE sonoservo_flags)
