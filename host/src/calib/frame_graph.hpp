// The frame graph: named coordinate frames joined by rigid transforms from calibration,
// tracking or design (docs/calibration.md). A lookup composes the stored transforms along the
// shortest chain between two frames, inverting edges as needed, like PLUS's transform repository.
// Convention: T_to_from maps a point in frame `from` into frame `to` (p_to = T_to_from * p_from);
// lengths in mm. Frame names are PLUS-style identifiers: [A-Za-z][A-Za-z0-9_]*.
// Pure: Eigen and the standard library; no exceptions.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "calib/rigid.hpp"

namespace sonoservo::host::calib {

/// How far |R^T R - I| (Frobenius) may be from 0 for a matrix to count as rigid.
inline constexpr double kRigidTolerance = 1e-6;

/// One rigid transform between two frames: `to_from` = T_to_from.
struct Transform {
  std::string from;  ///< frame the transform maps points out of
  std::string to;    ///< frame the transform maps points into
  Iso3 to_from = Iso3::Identity();
  /// RMS error [mm] reported by the calibration that produced it; NaN = unknown.
  double error_mm = std::numeric_limits<double>::quiet_NaN();
  std::string date;               ///< free text, e.g. ISO 8601 or PLUS "MMDDYY_HHMMSS"
  std::int64_t timestamp_ns = 0;  ///< when it was measured (0 = not recorded)
  bool valid = true;              ///< false: kept but never used by lookup()
};

/// The result of FrameGraph::lookup().
struct FrameLookup {
  bool ok = false;
  Iso3 to_from = Iso3::Identity();  ///< T_to_from composed along `path`
  /// Frames visited, starting at `from` and ending at `to` (one entry when from == to).
  std::vector<std::string> path;
  /// Root-sum-square of the edges' error_mm along the path [mm]; NaN if any is unknown.
  double error_mm = std::numeric_limits<double>::quiet_NaN();
  std::string error;  ///< why ok is false, as a sentence
};

/// True when `name` is a PLUS-style frame identifier ([A-Za-z][A-Za-z0-9_]*).
bool is_frame_name(std::string_view name);

/// Checks that m is a rigid transform: finite entries, last row (0 0 0 1), |R^T R - I| <=
/// tolerance (Frobenius norm of the 3x3 part) and det R > 0. On failure `why` gets a sentence
/// such as "the rotation part is not orthonormal (|R^T R - I| = 0.02)".
bool check_rigid(const Eigen::Matrix4d& m, std::string& why, double tolerance = kRigidTolerance);

/// Shortest text that reads back to exactly the same double (std::to_chars), e.g. "0.1", "-3e-07".
std::string format_exact(double v);
/// Parses a whole decimal number (leading '+' allowed, e.g. "1e-3"); false on anything else.
bool parse_number(std::string_view text, double& out);

class FrameGraph {
 public:
  /// Adds a frame without transforms (no-op if present). False with `error` for a bad name.
  bool add_frame(std::string_view name, std::string& error);
  /// Adds t, or replaces the transform already stored between t.from and t.to in either
  /// direction (the new one keeps the old one's place in transforms()). Refuses from == to,
  /// empty or non-identifier names, a non-rigid matrix (see check_rigid) and a negative or
  /// infinite error_mm; then returns false, sets `error` and leaves the graph unchanged.
  bool set(Transform t, std::string& error);
  /// Removes the transform between a and b (either direction); false if there was none.
  /// The frames stay in the graph.
  bool remove(std::string_view a, std::string_view b);
  /// The transform stored between a and b in whichever direction it was stored; nullptr if none.
  [[nodiscard]] const Transform* find(std::string_view a, std::string_view b) const;
  [[nodiscard]] bool has_frame(std::string_view name) const;
  /// T_to_from along the shortest chain (fewest edges; ties broken by frame name) of valid
  /// transforms. Errors: "unknown frame 'Foo'", "no path from Stylus to Reference: Stylus is
  /// connected to {StylusTip}; Reference to {Tracker}", or, when only invalid transforms would
  /// join them, "no valid path from A to C: the transform B->C is marked invalid".
  [[nodiscard]] FrameLookup lookup(std::string_view to, std::string_view from) const;
  /// All frames, sorted by name.
  [[nodiscard]] std::vector<std::string> frames() const;
  /// All transforms in the order they were first set.
  [[nodiscard]] const std::vector<Transform>& transforms() const { return transforms_; }
  [[nodiscard]] bool empty() const { return frames_.empty(); }
  void clear();

 private:
  std::set<std::string, std::less<>> frames_;
  std::vector<Transform> transforms_;
};

}  // namespace sonoservo::host::calib
