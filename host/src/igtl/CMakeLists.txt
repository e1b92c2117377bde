# sonoservo_igtl: OpenIGTLink server and client (docs/openigtlink.md). Packing and unpacking go
# through the Debian OpenIGTLink library's message classes (codec.cpp); the sockets are a thin
# non-blocking POSIX shell (tcp.cpp, peer.cpp) so that poll() never blocks past its timeout.
find_package(OpenIGTLink REQUIRED PATHS /usr/lib/openigtlink NO_DEFAULT_PATH)
if(NOT TARGET sonoservo::OpenIGTLink)
  find_library(SONOSERVO_OPENIGTLINK_LIBRARY NAMES ${OpenIGTLink_LIBRARIES}
               HINTS ${OpenIGTLink_LIBRARY_DIRS} REQUIRED)
  add_library(sonoservo::OpenIGTLink UNKNOWN IMPORTED GLOBAL)
  # Imported include directories are system ones: the library's headers stay out of -Werror.
  set_target_properties(sonoservo::OpenIGTLink PROPERTIES
    IMPORTED_LOCATION ${SONOSERVO_OPENIGTLINK_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES "${OpenIGTLink_INCLUDE_DIRS}")
endif()

add_library(sonoservo_igtl STATIC codec.cpp codec_encode.cpp tcp.cpp peer.cpp server.cpp client.cpp)
# Users include "igtl/server.hpp", "igtl/client.hpp".
target_include_directories(sonoservo_igtl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_igtl PUBLIC sonoservo_volume sonoservo_protocol_io Eigen3::Eigen
                      PRIVATE sonoservo::OpenIGTLink sonoservo_flags)
