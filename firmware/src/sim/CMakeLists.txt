# In-process simulated joints (pure logic; uses the board description's header-only types).
add_library(sonoservo_sim STATIC sim_joints.cpp)
target_include_directories(sonoservo_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_sim PUBLIC Eigen3::Eigen PRIVATE sonoservo_flags)
