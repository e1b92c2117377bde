// The frame graph as PLUS toolkit CoordinateDefinitions, so calibrations move into a PLUS
// device-set configuration used by PLUS Server, fCal and 3D Slicer (docs/calibration.md):
//
//   <PlusConfiguration version="2.1">
//     <CoordinateDefinitions>
//       <Transform From="StylusTip" To="Stylus" Matrix="1 0 0 210.7  0 1 0 0  0 0 1 0  0 0 0 1"
//                  Error="0.55" Date="011712_104430" />
//     </CoordinateDefinitions>
//   </PlusConfiguration>
//
// Matrix: 16 numbers, row-major, whitespace separated; T_To_From (maps points in From into To),
// mm. Error: RMS calibration error [mm] (PLUS writes it only when > 0; absent or negative =
// unknown). Date: kept as written (PLUS uses "MMDDYY_HHMMSS"). Valid="FALSE" marks an invalid
// transform (as PLUS does). Other attributes (e.g. Persistent) are ignored on import and kept
// by merge_plus_xml. timestamp_ns is not part of the PLUS form and is not written.
//
// Rigid vs scaled: the FrameGraph holds rigid transforms only. PLUS writes about six
// significant digits, so on import a matrix counts as rigid when |R^T R - I| <= 1e-4; it is
// then projected onto the nearest rotation (SVD) before it enters the graph. A matrix whose
// 3x3 part is R * diag(sx, sy, sz) with scale away from 1 (an ImageToProbe calibration carries
// the pixel spacing, e.g. 0.107 mm/pixel) goes to the `scaled` list when the caller passes one,
// and is an error otherwise.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "calib/frame_graph.hpp"

namespace sonoservo::host::calib {

/// |R^T R - I| tolerance for matrices read from PLUS (six significant digits).
inline constexpr double kPlusRigidTolerance = 1e-4;

/// A PLUS transform with scale: matrix = [R * diag(scale) | t; 0 0 0 1].
struct ScaledTransform {
  std::string from;
  std::string to;
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();  ///< as written in the file
  Iso3 rigid = Iso3::Identity();  ///< R (nearest rotation) and t [mm] of the decomposition
  /// Per-axis scale of `from` [to-units per from-unit, e.g. mm/pixel]; scale.z() < 0 for a
  /// mirrored matrix (det < 0).
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  double error_mm = std::numeric_limits<double>::quiet_NaN();  ///< NaN = unknown
  std::string date;
  bool valid = true;
  int line = 0;  ///< line of the Transform element (0 when not read from a file)
};

/// Reads the Transform elements of the first CoordinateDefinitions element found anywhere
/// under the root (normally PlusConfiguration/CoordinateDefinitions) and adds them to `out`
/// (replacing transforms between the same frames). Scaled matrices go to `*scaled` when it is
/// not null (it is cleared first). On failure returns false, sets `error` ("file:line: problem",
/// e.g. missing From/To/Matrix, wrong count, not rigid, malformed XML) and leaves `out` and
/// `*scaled` unchanged.
bool from_plus_xml(std::string_view xml, std::string_view file_name, FrameGraph& out,
                   std::string& error, std::vector<ScaledTransform>* scaled = nullptr);

/// A new PlusConfiguration holding one CoordinateDefinitions with every transform of the graph
/// (Valid="FALSE" on invalid ones) followed by the scaled ones. Frames without transforms have
/// no PLUS form and are not written.
std::string to_plus_xml(const FrameGraph& graph, const std::vector<ScaledTransform>& scaled = {});

/// The result of merge_plus_xml().
struct PlusMerge {
  bool ok = false;
  std::string xml;    ///< the updated configuration
  std::string error;  ///< why ok is false
};

/// `existing_xml` (named `file_name` in errors) with its CoordinateDefinitions updated: a
/// Transform element between the same two frames (either direction) is rewritten in the
/// graph's direction (From, To, Matrix, Error, Date, Valid; other attributes kept; later
/// duplicates removed), the others are appended; transforms only in the file stay. Creates
/// CoordinateDefinitions under the root if it has none. Everything else is kept (formatting is
/// re-indented).
PlusMerge merge_plus_xml(std::string_view existing_xml, std::string_view file_name,
                         const FrameGraph& graph, const std::vector<ScaledTransform>& scaled = {});

}  // namespace sonoservo::host::calib
