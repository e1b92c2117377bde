// OpenIGTLink packing through the library's message classes (codec.hpp): the sending half of
// the codec (codec.cpp receives). Everything below names the library as ::igtl:: (this file is
// inside sonoservo::igtl).
#include "igtl/codec.hpp"

#include <igtlImageMessage.h>
#include <igtlPointMessage.h>
#include <igtlPositionMessage.h>
#include <igtlSensorMessage.h>
#include <igtlStatusMessage.h>
#include <igtlTimeStamp.h>
#include <igtlTransformMessage.h>
#include <igtl_image.h>
#include <igtl_point.h>
#include <igtl_unit.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace sonoservo::igtl {
namespace {

constexpr std::size_t kPointNameMax = IGTL_POINT_LEN_NAME - 1;
constexpr std::size_t kPointGroupMax = IGTL_POINT_LEN_GROUP_NAME - 1;
constexpr std::size_t kErrorNameMax = 19;

bool printable(const std::string& s) {
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c > 0x7e) return false;
  }
  return true;
}

bool set_common(::igtl::MessageBase& m, const std::string& device, std::int64_t timestamp_ns,
                std::string& error) {
  if (device.empty() || device.size() > kMaxDeviceName || !printable(device)) {
    error = "device name must be 1 to 20 printable ASCII characters: \"";
    error.append(device).append("\"");
    return false;
  }
  if (timestamp_ns < 0 ||
      timestamp_ns / 1'000'000'000 > std::numeric_limits<std::uint32_t>::max()) {
    error = "timestamp out of the IGTL range (0 to 2^32 s since 1970)";
    return false;
  }
  m.SetDeviceName(device.c_str());
  ::igtl::TimeStamp::Pointer ts = ::igtl::TimeStamp::New();
  ts->SetTime(static_cast<::igtlUint32>(timestamp_ns / 1'000'000'000),
              static_cast<::igtlUint32>(timestamp_ns % 1'000'000'000));
  m.SetTimeStamp(ts);
  return true;
}

}  // namespace

struct Packed::Impl {
  ::igtl::MessageBase::Pointer msg;
};

struct PackAccess {
  static void set(Packed& p, const ::igtl::MessageBase::Pointer& m) {
    p.impl_ = std::make_unique<Packed::Impl>();
    p.impl_->msg = m;
  }
};

Packed::Packed() = default;
Packed::~Packed() = default;
Packed::Packed(Packed&&) noexcept = default;
Packed& Packed::operator=(Packed&&) noexcept = default;

std::span<const std::byte> Packed::bytes() const {
  if (!impl_ || !impl_->msg) return {};
  return {static_cast<const std::byte*>(impl_->msg->GetPackPointer()),
          static_cast<std::size_t>(impl_->msg->GetPackSize())};
}

bool encode(const TransformMsg& m, Packed& out, std::string& error) {
  const Eigen::Matrix4d& M = m.T.matrix();
  if (!M.allFinite()) {
    error = "transform holds a non-finite number";
    return false;
  }
  ::igtl::TransformMessage::Pointer msg = ::igtl::TransformMessage::New();
  if (!set_common(*msg, m.device, m.timestamp_ns, error)) return false;
  ::igtl::Matrix4x4 a;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) a[r][c] = static_cast<float>(M(r, c));
  }
  msg->SetMatrix(a);
  msg->Pack();
  PackAccess::set(out, msg.GetPointer());
  return true;
}

bool encode(const PositionMsg& m, Packed& out, std::string& error) {
  const Eigen::Quaterniond q = m.orientation.normalized();
  if (!m.position_mm.allFinite() || !q.coeffs().allFinite()) {
    error = "position holds a non-finite number";
    return false;
  }
  ::igtl::PositionMessage::Pointer msg = ::igtl::PositionMessage::New();
  if (!set_common(*msg, m.device, m.timestamp_ns, error)) return false;
  msg->SetPackType(::igtl::PositionMessage::ALL);
  msg->SetPosition(static_cast<float>(m.position_mm.x()), static_cast<float>(m.position_mm.y()),
                   static_cast<float>(m.position_mm.z()));
  msg->SetQuaternion(static_cast<float>(q.x()), static_cast<float>(q.y()),
                     static_cast<float>(q.z()), static_cast<float>(q.w()));
  msg->Pack();
  PackAccess::set(out, msg.GetPointer());
  return true;
}

bool encode(const PointMsg& m, Packed& out, std::string& error) {
  ::igtl::PointMessage::Pointer msg = ::igtl::PointMessage::New();
  if (!set_common(*msg, m.device, m.timestamp_ns, error)) return false;
  for (const PointMsg::Point& p : m.points) {
    if (p.name.size() > kPointNameMax || p.group.size() > kPointGroupMax || !printable(p.name) ||
        !printable(p.group)) {
      error = "point name (at most 63) or group (at most 31) too long or not printable: \"";
      error.append(p.name).append("\"");
      return false;
    }
    if (!p.position_mm.allFinite() || !std::isfinite(p.radius_mm)) {
      error = "point holds a non-finite number";
      return false;
    }
    ::igtl::PointElement::Pointer e = ::igtl::PointElement::New();
    e->SetName(p.name.c_str());
    e->SetGroupName(p.group.c_str());
    e->SetPosition(static_cast<float>(p.position_mm.x()), static_cast<float>(p.position_mm.y()),
                   static_cast<float>(p.position_mm.z()));
    e->SetRadius(static_cast<float>(p.radius_mm));
    e->SetOwner("");
    msg->AddPointElement(e);
  }
  msg->Pack();
  PackAccess::set(out, msg.GetPointer());
  return true;
}

bool encode(const StatusMsg& m, Packed& out, std::string& error) {
  if (m.code < 0 || m.code > 0xffff) {
    error = "status code out of 0..65535";
    return false;
  }
  if (m.error_name.size() > kErrorNameMax || !printable(m.error_name) ||
      m.status.find('\0') != std::string::npos) {
    error = "status error name over 19 characters or not printable, or status holds a NUL";
    return false;
  }
  ::igtl::StatusMessage::Pointer msg = ::igtl::StatusMessage::New();
  if (!set_common(*msg, m.device, m.timestamp_ns, error)) return false;
  msg->SetCode(m.code);
  msg->SetSubCode(m.subcode);
  msg->SetErrorName(m.error_name.c_str());
  msg->SetStatusString(m.status.c_str());
  msg->Pack();
  PackAccess::set(out, msg.GetPointer());
  return true;
}

bool encode(const SensorMsg& m, Packed& out, std::string& error) {
  if (m.values.size() > kMaxSensorValues) {
    error = "SENSOR holds at most 255 readings";
    return false;
  }
  for (const double v : m.values) {
    if (!std::isfinite(v)) {
      error = "SENSOR reading is not finite";
      return false;
    }
  }
  ::igtl::SensorMessage::Pointer msg = ::igtl::SensorMessage::New();
  if (!set_common(*msg, m.device, m.timestamp_ns, error)) return false;
  msg->SetLength(static_cast<unsigned>(m.values.size()));
  msg->SetUnit(m.unit);
  for (std::size_t i = 0; i < m.values.size(); ++i)
    msg->SetValue(static_cast<unsigned>(i), m.values[i]);
  msg->Pack();
  // The status byte is reserved; the library always packs 0 and has no setter.
  PackAccess::set(out, msg.GetPointer());
  return true;
}

std::uint64_t unit_millivolt() {
  ::igtl::Unit::Pointer u = ::igtl::Unit::New();
  u->SetPrefix(IGTL_UNIT_PREFIX_MILLI);
  u->Append(IGTL_UNIT_SI_DERIVED_VOLT, 1);
  return u->Pack();
}

bool encode_image(const std::string& device, const volume::Volume& v,
                  const Eigen::Isometry3d& T_ref_image, std::int64_t timestamp_ns, Packed& out,
                  std::string& error) {
  const volume::VolumeGeometry& g = v.geometry;
  if (v.element_type != volume::ElementType::kU8) {
    error = "IMAGE is sent as uint8 only; the volume is ";
    error.append(volume::element_name(v.element_type));
    return false;
  }
  for (const std::size_t d : g.dims) {
    if (d < 1 || d > 0xffff) {
      error = "IMAGE dimensions must be 1 to 65535";
      return false;
    }
  }
  const std::size_t voxels = g.voxel_count();
  if (v.voxels.size() != voxels) {
    error = "volume buffer size does not match its dimensions";
    return false;
  }
  if (voxels + IGTL_IMAGE_HEADER_SIZE > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    error = "IMAGE over 2 GiB cannot be packed";
    return false;
  }
  const Eigen::Matrix4d M = T_ref_image.matrix() * g.T_space_index();
  if (!M.allFinite()) {
    error = "IMAGE geometry holds a non-finite number";
    return false;
  }
  float spacing[3];
  float norm[3][3];  // norm[c]: unit direction of voxel axis c
  for (int c = 0; c < 3; ++c) {
    const double s = M.block<3, 1>(0, c).norm();
    if (!(s > 0)) {
      error = "IMAGE geometry has a zero-length axis";
      return false;
    }
    spacing[c] = static_cast<float>(s);
    for (int r = 0; r < 3; ++r) norm[c][r] = static_cast<float>(M(r, c) / s);
  }
  const Eigen::Vector4d mid(static_cast<double>(g.dims[0] - 1) / 2.0,
                            static_cast<double>(g.dims[1] - 1) / 2.0,
                            static_cast<double>(g.dims[2] - 1) / 2.0, 1.0);
  const Eigen::Vector4d centre = M * mid;
  float origin[3] = {static_cast<float>(centre.x()), static_cast<float>(centre.y()),
                     static_cast<float>(centre.z())};

  ::igtl::ImageMessage::Pointer msg = ::igtl::ImageMessage::New();
  if (!set_common(*msg, device, timestamp_ns, error)) return false;
  msg->SetDimensions(static_cast<int>(g.dims[0]), static_cast<int>(g.dims[1]),
                     static_cast<int>(g.dims[2]));
  msg->SetSpacing(spacing);
  msg->SetScalarType(::igtl::ImageMessage::TYPE_UINT8);
  msg->SetNumComponents(1);
  msg->SetEndian(::igtl::ImageMessage::ENDIAN_LITTLE);
  msg->SetCoordinateSystem(::igtl::ImageMessage::COORDINATE_RAS);
  msg->SetNormals(norm[0], norm[1], norm[2]);
  msg->SetOrigin(origin);
  msg->AllocateScalars();
  if (static_cast<std::size_t>(msg->GetImageSize()) != voxels) {
    error = "the library sized the IMAGE differently";
    return false;
  }
  if (voxels > 0) std::memcpy(msg->GetScalarPointer(), v.voxels.data(), voxels);
  msg->Pack();
  PackAccess::set(out, msg.GetPointer());
  return true;
}

bool encode(const ImageMsg& m, Packed& out, std::string& error) {
  return encode_image(m.device, m.volume, m.T_ref_image, m.timestamp_ns, out, error);
}

bool encode(const Message& m, Packed& out, std::string& error) {
  return std::visit([&](const auto& x) { return encode(x, out, error); }, m);
}

}  // namespace sonoservo::igtl
