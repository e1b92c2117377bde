# sonoservo_detect: instrument detection in 3D ultrasound volumes (docs/detection.md): candidate
# voxels, the shaft line refined on intensities, the marker ridges and eqs. 7-8, eq. 4, and the
# temporal filter. Pure logic: Eigen, the tracking math and the volume types.
add_library(sonoservo_detect STATIC
  candidates.cpp
  strip.cpp
  surface_fit.cpp
  ridges.cpp
  edge_solve.cpp
  detector.cpp
  pose_filter.cpp)
# Users include "detect/detector.hpp".
target_include_directories(sonoservo_detect PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sonoservo_detect PUBLIC sonoservo_tracking sonoservo_volume Eigen3::Eigen
                      PRIVATE sonoservo_flags)
