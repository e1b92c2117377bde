# OpenIGTLink server and client (host/src/igtl): real sockets on 127.0.0.1, peers built only from
# the OpenIGTLink library's classes, bad input, round trips.
if(TARGET sonoservo_igtl)
  sonoservo_test(test_igtl test_library_peer.cpp test_library_server.cpp
                 test_bad_input.cpp test_roundtrip.cpp)
  target_link_libraries(test_igtl PRIVATE sonoservo_igtl sonoservo::OpenIGTLink)
endif()
