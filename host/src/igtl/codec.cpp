// OpenIGTLink codec over the library's message classes (codec.hpp): headers and the receiving
// half (codec_encode.cpp packs). Everything below names the library as ::igtl:: (this file is
// inside sonoservo::igtl).
#include "igtl/codec.hpp"

#include <igtlImageMessage.h>
#include <igtlMessageHeader.h>
#include <igtlPointMessage.h>
#include <igtlPositionMessage.h>
#include <igtlSensorMessage.h>
#include <igtlStatusMessage.h>
#include <igtlTransformMessage.h>
#include <igtl_header.h>
#include <igtl_image.h>
#include <igtl_point.h>
#include <igtl_position.h>
#include <igtl_sensor.h>
#include <igtl_transform.h>
#include <igtl_unit.h>
#include <igtl_util.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace sonoservo::igtl {
namespace {

constexpr std::uint64_t kStatusHeaderBytes = 30;  // code, subcode, error name (IGTL spec)
constexpr double kOrthoTolerance = 1e-4;

static_assert(kHeaderBytes == IGTL_HEADER_SIZE);

/// The characters before the first NUL of a fixed field; false if one is not printable ASCII.
bool field_text(const char* p, std::size_t n, std::string& out) {
  const std::size_t len = strnlen(p, n);
  for (std::size_t i = 0; i < len; ++i) {
    const auto c = static_cast<unsigned char>(p[i]);
    if (c < 0x20 || c > 0x7e) return false;
  }
  out.assign(p, len);
  return true;
}

bool finite(const float* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

std::int64_t stamp_ns(::igtl::MessageBase& m) {
  unsigned int sec = 0;
  unsigned int frac = 0;
  m.GetTimeStamp(&sec, &frac);
  return static_cast<std::int64_t>(sec) * 1'000'000'000 +
         static_cast<std::int64_t>(igtl_frac_to_nanosec(frac));
}

}  // namespace

std::int64_t timestamp_to_ns(std::uint64_t raw) {
  const auto sec = static_cast<std::int64_t>(raw >> 32);
  const auto frac = static_cast<igtl_uint32>(raw & 0xffffffffu);
  return sec * 1'000'000'000 + static_cast<std::int64_t>(igtl_frac_to_nanosec(frac));
}

Outcome parse_header(std::span<const std::byte, kHeaderBytes> bytes, std::uint64_t max_body_bytes,
                     HeaderInfo& out, std::string& why) {
  igtl_header h{};
  std::memcpy(&h, bytes.data(), sizeof h);
  igtl_header_convert_byte_order(&h);
  out.version = h.version;
  out.timestamp = h.timestamp;
  out.body_size = h.body_size;
  if (h.version != 1 && h.version != 2) {
    why = "bad header: version " + std::to_string(h.version);
    return Outcome::kFatal;
  }
  if (!field_text(h.name, sizeof h.name, out.type) || out.type.empty()) {
    why = "bad header: type name is not printable text";
    return Outcome::kFatal;
  }
  if (!field_text(h.device_name, sizeof h.device_name, out.device)) {
    why = "bad header: device name is not printable text";
    return Outcome::kFatal;
  }
  if (h.body_size > max_body_bytes) {
    why = "body of " + std::to_string(h.body_size) + " bytes is over the limit of " +
          std::to_string(max_body_bytes);
    return Outcome::kFatal;
  }
  return Outcome::kDecoded;
}

// ---------------------------------------------------------------------------------------------
// Receiving.

struct Incoming::Impl {
  ::igtl::MessageBase::Pointer msg;
  HeaderInfo info;
};

Incoming::Incoming() = default;
Incoming::~Incoming() = default;
Incoming::Incoming(Incoming&&) noexcept = default;
Incoming& Incoming::operator=(Incoming&&) noexcept = default;

Outcome Incoming::begin(std::span<const std::byte, kHeaderBytes> header, const HeaderInfo& info,
                        std::string& why) {
  impl_.reset();
  type_ = info.type;
  body_size_ = info.body_size;
  if (info.version != 1) {
    why = "header version 2 (OpenIGTLink 3 extended header and metadata) is not handled";
    return Outcome::kUnsupported;
  }
  const std::uint64_t n = info.body_size;
  ::igtl::MessageBase::Pointer msg;
  if (type_ == "TRANSFORM") {
    if (n != IGTL_TRANSFORM_SIZE) {
      why = "TRANSFORM body of " + std::to_string(n) + " bytes (48 expected)";
      return Outcome::kMalformed;
    }
    msg = ::igtl::TransformMessage::New();
  } else if (type_ == "POSITION") {
    if (n == IGTL_POSITION_MESSAGE_POSITON_ONLY_SIZE ||
        n == IGTL_POSITION_MESSAGE_WITH_QUATERNION3_SIZE) {
      why = "POSITION without the full quaternion is not handled";
      return Outcome::kUnsupported;
    }
    if (n != IGTL_POSITION_MESSAGE_DEFAULT_SIZE) {
      why = "POSITION body of " + std::to_string(n) + " bytes (28 expected)";
      return Outcome::kMalformed;
    }
    msg = ::igtl::PositionMessage::New();
  } else if (type_ == "POINT") {
    if (n % IGTL_POINT_ELEMENT_SIZE != 0) {
      why = "POINT body of " + std::to_string(n) + " bytes is not a whole number of points";
      return Outcome::kMalformed;
    }
    if (n == 0) {  // an empty list: nothing for the library to unpack
      impl_ = std::make_unique<Impl>();
      impl_->info = info;
      return Outcome::kDecoded;
    }
    msg = ::igtl::PointMessage::New();
  } else if (type_ == "STATUS") {
    if (n <= kStatusHeaderBytes) {
      why = "STATUS body of " + std::to_string(n) + " bytes (at least 31 expected)";
      return Outcome::kMalformed;
    }
    msg = ::igtl::StatusMessage::New();
  } else if (type_ == "SENSOR") {
    // The length byte is checked against the body in finish(), before the library reads it.
    if (n < IGTL_SENSOR_HEADER_SIZE || (n - IGTL_SENSOR_HEADER_SIZE) % sizeof(igtl_float64) != 0) {
      why = "SENSOR body of " + std::to_string(n) + " bytes is not 10 + 8 per reading";
      return Outcome::kMalformed;
    }
    msg = ::igtl::SensorMessage::New();
  } else if (type_ == "IMAGE") {
    if (n < IGTL_IMAGE_HEADER_SIZE) {
      why = "IMAGE body of " + std::to_string(n) + " bytes is shorter than its image header";
      return Outcome::kMalformed;
    }
    msg = ::igtl::ImageMessage::New();
  } else {
    why = "message type " + type_ + " is not handled";
    return Outcome::kUnknown;
  }

  ::igtl::MessageHeader::Pointer hdr = ::igtl::MessageHeader::New();
  hdr->InitPack();
  std::memcpy(hdr->GetPackPointer(), header.data(), kHeaderBytes);
  if ((hdr->Unpack() & ::igtl::MessageHeader::UNPACK_HEADER) == 0) {
    why = "the library refused the header";
    return Outcome::kMalformed;
  }
  msg->SetMessageHeader(hdr);  // its return is 0 for POSITION whatever happens; checked below
  msg->AllocatePack();
  if (msg->GetPackBodySize() < 0 || static_cast<std::uint64_t>(msg->GetPackBodySize()) != n ||
      msg->GetPackBodyPointer() == nullptr) {
    why = "the library allocated a body of the wrong size";
    return Outcome::kMalformed;
  }
  impl_ = std::make_unique<Impl>();
  impl_->msg = msg;
  impl_->info = info;
  return Outcome::kDecoded;
}

std::span<std::byte> Incoming::body() {
  if (!impl_ || !impl_->msg) return {};
  return {static_cast<std::byte*>(impl_->msg->GetPackBodyPointer()),
          static_cast<std::size_t>(body_size_)};
}

namespace {

Outcome finish_transform(::igtl::TransformMessage& m, TransformMsg& out, std::string& why) {
  ::igtl::Matrix4x4 a;
  m.GetMatrix(a);
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    if (!finite(a[r], 4)) {
      why = "TRANSFORM holds a non-finite number";
      return Outcome::kMalformed;
    }
    for (int c = 0; c < 4; ++c) M(r, c) = static_cast<double>(a[r][c]);
  }
  out.T.matrix() = M;
  return Outcome::kDecoded;
}

Outcome finish_position(::igtl::PositionMessage& m, PositionMsg& out, std::string& why) {
  float p[3];
  float q[4];
  m.GetPosition(p);
  m.GetQuaternion(q);
  if (!finite(p, 3) || !finite(q, 4)) {
    why = "POSITION holds a non-finite number";
    return Outcome::kMalformed;
  }
  out.position_mm = Eigen::Vector3f(p[0], p[1], p[2]).cast<double>();
  out.orientation = Eigen::Quaterniond(q[3], q[0], q[1], q[2]);  // IGTL order: x, y, z, w
  const double norm = out.orientation.norm();
  if (norm < 0.5 || norm > 1.5) {
    why = "POSITION quaternion is not a unit quaternion";
    return Outcome::kMalformed;
  }
  out.orientation.normalize();
  return Outcome::kDecoded;
}

/// The library copies the names with strncpy and no terminator: refuse names without one.
bool point_strings_terminated(std::span<const std::byte> body) {
  const std::size_t n = body.size() / IGTL_POINT_ELEMENT_SIZE;
  for (std::size_t i = 0; i < n; ++i) {
    igtl_point_element e{};
    std::memcpy(&e, body.data() + i * IGTL_POINT_ELEMENT_SIZE, sizeof e);
    if (std::memchr(e.name, 0, sizeof e.name) == nullptr ||
        std::memchr(e.group_name, 0, sizeof e.group_name) == nullptr ||
        std::memchr(e.owner, 0, sizeof e.owner) == nullptr)
      return false;
  }
  return true;
}

Outcome finish_point(::igtl::PointMessage& m, PointMsg& out, std::string& why) {
  const int n = m.GetNumberOfPointElement();
  out.points.reserve(static_cast<std::size_t>(n > 0 ? n : 0));
  for (int i = 0; i < n; ++i) {
    ::igtl::PointElement::Pointer e;
    m.GetPointElement(i, e);
    if (e.IsNull()) {
      why = "POINT element missing";
      return Outcome::kMalformed;
    }
    PointMsg::Point pt;
    if (!field_text(e->GetName(), IGTL_POINT_LEN_NAME, pt.name) ||
        !field_text(e->GetGroupName(), IGTL_POINT_LEN_GROUP_NAME, pt.group)) {
      why = "POINT name or group is not printable text";
      return Outcome::kMalformed;
    }
    float p[3];
    e->GetPosition(p);
    const float r = e->GetRadius();
    if (!finite(p, 3) || !std::isfinite(r)) {
      why = "POINT holds a non-finite number";
      return Outcome::kMalformed;
    }
    pt.position_mm = Eigen::Vector3f(p[0], p[1], p[2]).cast<double>();
    pt.radius_mm = static_cast<double>(r);
    out.points.push_back(std::move(pt));
  }
  return Outcome::kDecoded;
}

Outcome finish_status(::igtl::StatusMessage& m, StatusMsg& out) {
  out.code = m.GetCode();
  out.subcode = m.GetSubCode();
  const char* name = m.GetErrorName();  // a 20-char array inside the message, maybe unterminated
  out.error_name.assign(name, strnlen(name, kMaxDeviceName));
  out.status = m.GetStatusString();
  return Outcome::kDecoded;
}

Outcome finish_image(::igtl::ImageMessage& m, std::uint64_t body_size, ImageMsg& out,
                     std::string& why) {
  int dims[3] = {0, 0, 0};
  int sub[3] = {0, 0, 0};
  int off[3] = {0, 0, 0};
  m.GetDimensions(dims);
  m.GetSubVolume(sub, off);
  if (dims[0] < 1 || dims[1] < 1 || dims[2] < 1) {
    why = "IMAGE header version not handled, or empty dimensions";
    return Outcome::kUnsupported;
  }
  if (sub[0] != dims[0] || sub[1] != dims[1] || sub[2] != dims[2] || off[0] != 0 || off[1] != 0 ||
      off[2] != 0) {
    why = "IMAGE sub-volumes are not handled";
    return Outcome::kUnsupported;
  }
  if (m.GetScalarType() != ::igtl::ImageMessage::TYPE_UINT8 || m.GetNumComponents() != 1) {
    why = "IMAGE scalar type " + std::to_string(m.GetScalarType()) + " with " +
          std::to_string(m.GetNumComponents()) + " components (only 1-component uint8 handled)";
    return Outcome::kUnsupported;
  }
  const std::uint64_t voxels = static_cast<std::uint64_t>(dims[0]) *
                               static_cast<std::uint64_t>(dims[1]) *
                               static_cast<std::uint64_t>(dims[2]);
  if (voxels + IGTL_IMAGE_HEADER_SIZE != body_size) {
    why = "IMAGE of " + std::to_string(voxels) + " voxels in a body of " +
          std::to_string(body_size) + " bytes";
    return Outcome::kMalformed;
  }
  float spacing[3];
  m.GetSpacing(spacing);
  ::igtl::Matrix4x4 a;
  m.GetMatrix(a);
  bool ok = finite(spacing, 3) && spacing[0] > 0 && spacing[1] > 0 && spacing[2] > 0;
  for (int r = 0; r < 3; ++r) ok = ok && finite(a[r], 4);
  if (!ok) {
    why = "IMAGE matrix or spacing is not finite and positive";
    return Outcome::kMalformed;
  }
  Eigen::Matrix3d N;
  Eigen::Vector3d centre;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) N(r, c) = static_cast<double>(a[r][c]);
    centre(r) = static_cast<double>(a[r][3]);
  }
  for (int c = 0; c < 3; ++c) {
    const double len = N.col(c).norm();
    if (!(len > 1e-6)) {
      why = "IMAGE direction is degenerate";
      return Outcome::kMalformed;
    }
    N.col(c) /= len;
  }
  volume::VolumeGeometry g;
  g.dims = {static_cast<std::size_t>(dims[0]), static_cast<std::size_t>(dims[1]),
            static_cast<std::size_t>(dims[2])};
  g.ndims = dims[2] == 1 ? 2 : 3;
  g.spacing_mm = Eigen::Vector3f(spacing[0], spacing[1], spacing[2]).cast<double>();
  const Eigen::Vector3d half =
      g.spacing_mm.cwiseProduct(Eigen::Vector3d(dims[0] - 1, dims[1] - 1, dims[2] - 1)) / 2.0;
  out.T_ref_image = Eigen::Isometry3d::Identity();
  out.T_ref_image.translation() = centre;
  const bool rotation =
      (N.transpose() * N - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < kOrthoTolerance &&
      N.determinant() > 0;
  if (rotation) {  // the usual case: the IGTL matrix is the image pose
    out.T_ref_image.linear() = N;
    g.direction = Eigen::Matrix3d::Identity();
  } else {  // sheared or mirrored axes stay in the geometry; the pose is the centre only
    g.direction = N;
  }
  g.origin_mm = -(g.direction * half);
  out.volume.reset(g, volume::ElementType::kU8);
  std::memcpy(out.volume.voxels.data(), m.GetScalarPointer(), static_cast<std::size_t>(voxels));
  return Outcome::kDecoded;
}

}  // namespace

Outcome Incoming::finish(Message& out, std::string& why) {
  if (!impl_) {
    why = "no message begun";
    return Outcome::kMalformed;
  }
  const std::unique_ptr<Impl> impl = std::move(impl_);
  const std::string device = impl->info.device;
  const std::int64_t ts = timestamp_to_ns(impl->info.timestamp);
  if (!impl->msg) {  // empty POINT list
    PointMsg p;
    p.device = device;
    p.timestamp_ns = ts;
    out = std::move(p);
    return Outcome::kDecoded;
  }
  ::igtl::MessageBase& base = *impl->msg;
  const std::span<const std::byte> raw{static_cast<const std::byte*>(base.GetPackBodyPointer()),
                                       static_cast<std::size_t>(body_size_)};
  if (type_ == "POINT" && !point_strings_terminated(raw)) {
    why = "POINT name, group or owner without a terminator";
    return Outcome::kMalformed;
  }
  if (type_ == "SENSOR") {
    // The library sizes its unpacking by this byte, not by the body it was given.
    const auto larray = std::to_integer<std::uint64_t>(raw[0]);
    if (IGTL_SENSOR_HEADER_SIZE + larray * sizeof(igtl_float64) != body_size_) {
      why = "SENSOR length field says " + std::to_string(larray) + " readings, the body holds " +
            std::to_string((body_size_ - IGTL_SENSOR_HEADER_SIZE) / sizeof(igtl_float64));
      return Outcome::kMalformed;
    }
  }
  if ((base.Unpack(1) & ::igtl::MessageHeader::UNPACK_BODY) == 0) {
    why = type_ + " body CRC mismatch";
    return Outcome::kMalformed;
  }
  if (auto* t = dynamic_cast<::igtl::TransformMessage*>(&base)) {
    TransformMsg m;
    m.device = device;
    m.timestamp_ns = stamp_ns(base);
    const Outcome o = finish_transform(*t, m, why);
    if (o == Outcome::kDecoded) out = std::move(m);
    return o;
  }
  if (auto* p = dynamic_cast<::igtl::PositionMessage*>(&base)) {
    PositionMsg m;
    m.device = device;
    m.timestamp_ns = stamp_ns(base);
    const Outcome o = finish_position(*p, m, why);
    if (o == Outcome::kDecoded) out = std::move(m);
    return o;
  }
  if (auto* p = dynamic_cast<::igtl::PointMessage*>(&base)) {
    PointMsg m;
    m.device = device;
    m.timestamp_ns = stamp_ns(base);
    const Outcome o = finish_point(*p, m, why);
    if (o == Outcome::kDecoded) out = std::move(m);
    return o;
  }
  if (auto* s = dynamic_cast<::igtl::StatusMessage*>(&base)) {
    StatusMsg m;
    m.device = device;
    m.timestamp_ns = stamp_ns(base);
    const Outcome o = finish_status(*s, m);
    if (o == Outcome::kDecoded) out = std::move(m);
    return o;
  }
  if (auto* sm = dynamic_cast<::igtl::SensorMessage*>(&base)) {
    SensorMsg m;
    m.device = device;
    m.timestamp_ns = stamp_ns(base);
    m.unit = sm->GetUnit();
    m.status = std::to_integer<std::uint8_t>(raw[1]);
    m.values.resize(sm->GetLength());
    for (unsigned i = 0; i < sm->GetLength(); ++i) {
      m.values[i] = sm->GetValue(i);
      if (!std::isfinite(m.values[i])) {
        why = "SENSOR reading " + std::to_string(i) + " is not finite";
        return Outcome::kMalformed;
      }
    }
    out = std::move(m);
    return Outcome::kDecoded;
  }
  if (auto* im = dynamic_cast<::igtl::ImageMessage*>(&base)) {
    ImageMsg m;
    m.device = device;
    m.timestamp_ns = stamp_ns(base);
    const Outcome o = finish_image(*im, body_size_, m, why);
    if (o == Outcome::kDecoded) out = std::move(m);
    return o;
  }
  why = "internal: unexpected message class";
  return Outcome::kMalformed;
}

}  // namespace sonoservo::igtl
