// OpenIGTLink messages as sonoservo sees them (docs/openigtlink.md): plain structs, decoded from
// and encoded to the wire by the OpenIGTLink library's own message classes (codec.hpp).
//
// Units: millimetres, nanoseconds since the Unix epoch (the IGTL header timestamp; 0 = none).
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "volume/volume.hpp"

namespace sonoservo::igtl {

/// The IANA-registered OpenIGTLink port.
inline constexpr int kDefaultPort = 18944;
/// Longest device name the header holds (characters).
inline constexpr std::size_t kMaxDeviceName = 20;
/// Default limit on one message body [bytes], checked before anything is allocated.
inline constexpr std::uint64_t kDefaultMaxBodyBytes = std::uint64_t{64} << 20;

/// IMAGE: one 3-D, one-component u8 volume.
///
/// OpenIGTLink places an image by a rotation (unit axis directions) and the position of the
/// image's centre. On receipt `T_ref_image` is exactly that (rotation = the direction columns,
/// translation = the centre [mm]) and `volume.geometry` is the image in its own frame: the
/// received spacing, identity direction, origin = -spacing ⊙ (dims - 1) / 2 (centred). In every
/// case, sent or received, voxel index → reference [mm] is
///     T_ref_image · volume.geometry.T_space_index()
/// and a sender may split that product any way it likes (the receiver sees the product).
struct ImageMsg {
  std::string device;
  std::int64_t timestamp_ns = 0;
  volume::Volume volume;
  Eigen::Isometry3d T_ref_image = Eigen::Isometry3d::Identity();  ///< image → reference [mm]
};

/// TRANSFORM: a rigid (or affine, passed as sent) 4×4 [mm].
struct TransformMsg {
  std::string device;
  std::int64_t timestamp_ns = 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
};

/// POSITION: a position and a unit quaternion (the 28-byte form only).
struct PositionMsg {
  std::string device;
  std::int64_t timestamp_ns = 0;
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

/// POINT: named fiducials (3D Slicer markups, targets).
struct PointMsg {
  struct Point {
    std::string name;   ///< up to 64 characters
    std::string group;  ///< up to 32 characters
    Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
    double radius_mm = 0.0;
  };
  std::string device;
  std::int64_t timestamp_ns = 0;
  std::vector<Point> points;
};

/// STATUS: a device's state (code 1 = OK; see igtl::StatusMessage for the codes).
struct StatusMsg {
  std::string device;
  std::int64_t timestamp_ns = 0;
  int code = 1;
  std::int64_t subcode = 0;
  std::string error_name;  ///< up to 20 characters
  std::string status;
};

/// SENSOR: up to 255 readings of one device (a hydrophone's energy, a force sensor's axes),
/// with the IGTL 64-bit unit field (igtl_unit.h; 0 = no unit, see unit_millivolt()).
struct SensorMsg {
  std::string device;
  std::int64_t timestamp_ns = 0;
  std::uint64_t unit = 0;
  std::uint8_t status = 0;  ///< reserved by the specification: read as received, sent as 0
  std::vector<double> values;
};

/// Most readings one SENSOR holds (its length field is one byte).
inline constexpr std::size_t kMaxSensorValues = 255;

using Message = std::variant<ImageMsg, TransformMsg, PositionMsg, PointMsg, StatusMsg, SensorMsg>;

/// What an endpoint has seen since it was opened. Never reset.
struct Counters {
  std::uint64_t images = 0;  ///< messages decoded, per type
  std::uint64_t transforms = 0;
  std::uint64_t positions = 0;
  std::uint64_t points = 0;
  std::uint64_t statuses = 0;
  std::uint64_t sensors = 0;
  std::uint64_t unknown = 0;      ///< well-framed messages of types not handled (STRING, GET_*…)
  std::uint64_t unsupported = 0;  ///< handled types in a form not handled (non-u8 image, 2-D
                                  ///< sub-volume, header version 2, short POSITION, …)
  std::uint64_t malformed = 0;    ///< bad header, CRC mismatch, bad body, body over the limit
  std::uint64_t stalled = 0;      ///< peers dropped for stopping mid-message
  std::uint64_t connects = 0;
  std::uint64_t disconnects = 0;   ///< every connection that ended, for whatever reason
  std::uint64_t sent = 0;          ///< messages queued to a peer (one per peer)
  std::uint64_t send_dropped = 0;  ///< messages not queued: peer's send backlog full
  std::uint64_t bytes_received = 0;
  std::uint64_t bytes_sent = 0;
};

/// Limits shared by Server and Client.
struct Limits {
  std::uint64_t max_body_bytes = kDefaultMaxBodyBytes;
  /// A peer that has sent part of a message and nothing more for this long is dropped.
  int stall_timeout_ms = 2000;
  /// A peer whose unsent backlog exceeds this gets no further messages until it drains.
  std::size_t max_send_backlog_bytes = std::size_t{32} << 20;
};

}  // namespace sonoservo::igtl
