# Kinematic models of the robots (pure logic: Eigen fixed-size, no OS headers, no allocation).
add_library(sonoservo_kinematics STATIC
  cartesian3.cpp
  phantom_premium.cpp
  dh_chain.cpp
  dls.cpp
  arm5.cpp
  serial_dh.cpp
  factory.cpp)
target_include_directories(sonoservo_kinematics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_kinematics PUBLIC Eigen3::Eigen PRIVATE sonoservo_flags)
