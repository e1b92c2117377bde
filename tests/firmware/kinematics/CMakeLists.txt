sonoservo_test(test_kinematics
  test_cartesian3.cpp
  test_phantom_premium.cpp
  test_dh_chain.cpp
  test_arm5.cpp
  test_serial_dh.cpp
  test_dls.cpp
  test_factory.cpp
  test_no_allocation.cpp)
target_link_libraries(test_kinematics PRIVATE sonoservo_kinematics)
# test_no_allocation.cpp counts every malloc made from code linked into the executable.
target_link_options(test_kinematics PRIVATE -Wl,--wrap=malloc)
