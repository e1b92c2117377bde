// What `sonoservo track follow` reports at the end of a run: printed as sentences, and with
// --summary FILE written as YAML for scripts (`experiment following --real-time` reads it back
// instead of parsing the sentences).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>

namespace sonoservo::host {

struct FollowSummary {
  // Goals and frames.
  std::uint64_t goals = 0;              ///< GOALs from marker frames
  std::uint64_t target_invalid = 0;     ///< target-invalid GOALs (marker not seen)
  std::uint64_t marker_lost = 0;        ///< times the marker went from seen to not seen
  std::uint64_t outside_workspace = 0;  ///< goals outside the workspace, sent as target invalid
  std::uint64_t frames_dropped = 0;     ///< frames replaced before the control thread took them
  std::uint64_t other_devices = 0;      ///< TRANSFORMs / POSITIONs of other devices
  // OpenIGTLink.
  std::uint64_t igtl_unknown = 0;
  std::uint64_t igtl_bad = 0;  ///< malformed or unsupported
  std::uint64_t igtl_disconnects = 0;
  // Latency from a tracker frame's stamp to its GOAL leaving [ms].
  double latency_median_ms = 0.0;
  double latency_p95_ms = 0.0;
  // The controller, from its NACKs, FAULT events and the last STATE.
  std::uint64_t refusals = 0;
  std::string last_refusal;  ///< the last NACK's reason in words, "" when none
  std::size_t faults_raised = 0;
  double loop_p50_us = 0.0;
  double loop_p99_us = 0.0;
  double loop_max_us = 0.0;
  std::uint32_t overruns = 0;
  std::uint64_t cycles = 0;
  // EPT (--ept).
  bool ept = false;
  std::string ept_phase;  ///< "done", "scanning", "gave up", "waiting for the probe to be still"
  std::size_t ept_scans = 0;
  std::size_t ept_abandoned = 0;
  std::uint64_t ept_readings = 0;
  std::uint64_t ept_dropped = 0;
  Eigen::Vector3d ept_correction_mm = Eigen::Vector3d::Zero();  ///< base frame, when done
  // B-mode alignment (--bmode).
  bool bmode = false;
  std::uint64_t bmode_pairs = 0;   ///< image pairs received
  std::uint64_t bmode_images = 0;  ///< IMAGEs whose dots were extracted
  std::size_t bmode_used = 0;
  double bmode_dots_per_pair = 0.0;
  std::uint64_t bmode_dropped = 0;
  Eigen::Vector3d bmode_correction_mm = Eigen::Vector3d::Zero();  ///< goal frame

  [[nodiscard]] bool ept_done() const { return ept && ept_phase == "done"; }
};

/// The summary as sentences on stdout.
void print_follow_summary(const FollowSummary& s);
/// Writes the summary as YAML to `path`. False with `error` naming the file.
bool write_follow_summary(const std::string& path, const FollowSummary& s, std::string& error);
/// Reads a summary written by write_follow_summary. False with `error` naming the file and the
/// key that is missing or malformed.
bool read_follow_summary(const std::string& path, FollowSummary& s, std::string& error);

}  // namespace sonoservo::host
