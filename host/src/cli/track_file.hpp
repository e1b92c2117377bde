// `sonoservo track file INPUT`: the tracking pipeline (detect::Detector, then detect::PoseFilter)
// on the volumes of a file, one CSV row per volume.
//
// INPUT is a volume (.mha, .mhd, .nrrd, .nhdr) or a tracked sequence (.igs.mha, .seq.nrrd); the
// format is read from the content (volume/volume_io.hpp). Frames are detected in file order and
// filtered with the frame's Timestamp [s]; a frame without one is taken at f / 25 Hz (frame f).
// Poses are in the image frame I of docs/tracking.md: millimetres along the voxel axes from the
// centre of voxel (0, 0, 0), so only the spacing is used, not the file's origin or direction.
//
// Columns (units in the header names): frame, timestamp_s, status (detect::to_string), raw_ok,
// confidence [0, 1], tip_{x,y,z}_mm, axis_{x,y,z} (unit, towards the tip), theta_deg, t_mm,
// ridges (contour maxima found), residual_mm (eqs. 7–8), filt_valid, filt_event (accepted,
// gated, coasted, initialised, lost), filt_tip_{x,y,z}_mm, filt_theta_deg, filt_t_mm, T_source
// (filtered, raw or none), T_i_m_{r}{c} for r < 3, c < 4 (the top 3×4 of the instrument frame in
// I, row-major: the filtered pose when valid, else the raw one when ok, else empty), and the
// detector's stage times candidates_us, shaft_us, marker_us, total_us [µs] (steady clock).
// Raw pose fields are empty unless raw_ok; filtered ones unless filt_valid (all of them with
// --no-filter). A volume that is not 3-D u8 is a row with the detector's bad-volume status.
#pragma once

#include <string>
#include <vector>

namespace sonoservo::host {

struct TrackFileOptions {
  std::string input;              ///< volume or sequence file
  std::string output;             ///< CSV file; empty: stdout
  int depth_axis = 1;             ///< image axis pointing away from the scan head (0, 1, 2)
  std::string method = "robust";  ///< robust | paper (DetectorOptions::shaft_method)
  bool no_filter = false;         ///< raw detections only: no PoseFilter, filt_* columns empty
  std::vector<double> tip_hint;   ///< optional rough direction towards the tip (3 values, I)
  bool quiet = false;             ///< no summary line on stderr
};

/// Runs the command; returns the exit code: 0 done (whatever was detected), 2 bad option (the
/// message names it), 1 the input cannot be read (the reader's message: file, line, field) or
/// the output cannot be written.
int run_track_file(const TrackFileOptions& opt);

}  // namespace sonoservo::host
