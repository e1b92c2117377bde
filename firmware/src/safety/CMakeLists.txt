add_library(sonoservo_safety STATIC supervisor.cpp)
target_include_directories(sonoservo_safety PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_safety PUBLIC sonoservo_motion sonoservo_protocol Eigen3::Eigen
                      PRIVATE sonoservo_flags)
