# sonoservo: host-side command line. sonoservo_host holds the link and the commands so tests can
# call them; main.cpp only parses the command line.
add_library(sonoservo_host STATIC
  src/link/host_link.cpp
  src/cli/keygen.cpp
  src/cli/demo.cpp
  src/cli/spawn.cpp)
target_include_directories(sonoservo_host PUBLIC src)
target_link_libraries(sonoservo_host PUBLIC sonoservo_protocol_io PRIVATE sonoservo_flags)

add_executable(sonoservo src/main.cpp)
target_link_libraries(sonoservo PRIVATE sonoservo_host CLI11::CLI11 sonoservo_flags)
