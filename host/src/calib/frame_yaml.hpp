// The frame graph as YAML (docs/calibration.md). Schema:
//
//   frames: [Reference, Stylus, StylusTip, Tracker]   # optional; isolated frames allowed
//   transforms:                                       # optional
//     - from: Stylus          # T_to_from maps points in `from` into `to`
//       to: Tracker
//       matrix: [1, 0, 0, 10,    # 16 numbers, row-major, last row 0 0 0 1;
//                0, 1, 0, 20,    # translation in mm; the 3x3 part a rotation
//                0, 0, 1, 30,    # (|R^T R - I| <= 1e-6, det +1)
//                0, 0, 0, 1]
//       error_mm: 0.31                  # optional RMS calibration error [mm]; absent = unknown
//       date: "2026-12-13T22:00:00Z"    # optional free text (PLUS style "121326_220000" too)
//       timestamp_ns: 0                 # optional integer
//       valid: true                     # optional, default true
//     - from: StylusTip
//       to: Stylus
//       rotation: [1, 0, 0, 0]          # instead of matrix: unit quaternion w, x, y, z
//       translation_mm: [0, 0, 210.7]   #   (normalised; |q| must be within 1e-3 of 1)
//
//   report: {...}   # optional, ignored: the accuracy report `sonoservo calib` writes alongside
//
// Other unknown keys are errors (they are usually typos), as is a second transform between the
// same two frames. Errors name file:line:column, e.g. "calib.yaml:7:13: matrix: expected 16
// numbers, got 12". to_yaml writes every number with the shortest digits that read back exactly.
#pragma once

#include <string>
#include <string_view>

#include "calib/frame_graph.hpp"

namespace sonoservo::host::calib {

/// The whole graph as YAML in the schema above (frames sorted, transforms in graph order).
std::string to_yaml(const FrameGraph& graph);

/// Parses `text` (named `file_name` in errors) and adds its frames and transforms to `out`
/// (replacing transforms between the same frames). On failure returns false, sets `error`
/// ("file:line:column: problem") and leaves `out` unchanged.
bool from_yaml(std::string_view text, std::string_view file_name, FrameGraph& out,
               std::string& error);

}  // namespace sonoservo::host::calib
