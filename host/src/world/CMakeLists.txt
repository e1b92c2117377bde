# sonoservo_world: the closed loop of the servoing paper in one process on one simulated clock
# (docs/experiments.md): the real controller (firmware JointController on simulated joints), the
# simulated 3D ultrasound scanner, the real tracker, the servo policy and the online port
# estimate. Pure logic: time is a counter, no OS headers, deterministic for a seed.
add_library(sonoservo_world STATIC servo_policy.cpp world_geometry.cpp lockstep.cpp
            experiments.cpp sim_scanner.cpp following.cpp probe_follow.cpp
            ept_scan.cpp bmode_align.cpp ept_follow.cpp bmode_image.cpp)
target_include_directories(sonoservo_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_world PUBLIC sonoservo_control sonoservo_board sonoservo_sim
                      sonoservo_sim_us sonoservo_detect sonoservo_tracking sonoservo_calib_points
                      sonoservo_calib_frames
                      PRIVATE sonoservo_flags)
