// OpenIGTLink packing and unpacking through the library's own classes (igtl::MessageHeader,
// igtl::TransformMessage, ImageMessage, PositionMessage, PointMessage, StatusMessage,
// SensorMessage) and its C header struct; no hand-written wire format. The checks here are the ones
// the library leaves out (body sizes, string terminators, sub-volumes, finite numbers), made before
// any library call could read past a buffer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "igtl/messages.hpp"

namespace igtl {
class MessageBase;
}

namespace sonoservo::igtl {

/// Bytes of the OpenIGTLink header (IGTL_HEADER_SIZE).
inline constexpr std::size_t kHeaderBytes = 58;

/// What one message's fate was.
enum class Outcome : std::uint8_t {
  kDecoded,      ///< a Message came out
  kUnknown,      ///< type not handled; body skipped
  kUnsupported,  ///< handled type in a form not handled; body skipped
  kMalformed,    ///< bad body or CRC; framing intact, body skipped
  kFatal,        ///< bad header or body over the limit: framing lost, drop the peer
};

/// The header's fields, read with the library's igtl_header struct and byte-order converter.
struct HeaderInfo {
  std::uint16_t version = 0;
  std::string type;
  std::string device;
  std::uint64_t timestamp = 0;  ///< raw: seconds << 32 | fraction
  std::uint64_t body_size = 0;
};

/// Parses and checks a header: version 1 or 2, printable NUL-padded type and device, body size
/// at most `max_body_bytes`. kFatal with `why` when it fails.
Outcome parse_header(std::span<const std::byte, kHeaderBytes> bytes, std::uint64_t max_body_bytes,
                     HeaderInfo& out, std::string& why);

/// A library message whose body is being received straight into its pack buffer.
class Incoming {
 public:
  Incoming();
  ~Incoming();
  Incoming(Incoming&&) noexcept;
  Incoming& operator=(Incoming&&) noexcept;
  Incoming(const Incoming&) = delete;
  Incoming& operator=(const Incoming&) = delete;

  /// Starts a message from its checked header. kDecoded: `body()` is the buffer to fill; any
  /// other outcome: nothing allocated, the caller skips `info.body_size` bytes.
  Outcome begin(std::span<const std::byte, kHeaderBytes> header, const HeaderInfo& info,
                std::string& why);
  /// Where the body goes (`info.body_size` bytes); empty before begin().
  std::span<std::byte> body();
  /// Checks the CRC and unpacks the filled body into `out`. Releases the library message.
  Outcome finish(Message& out, std::string& why);

 private:
  std::string type_;
  std::uint64_t body_size_ = 0;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A packed message (header + body in network order), ready to send; shared by all peers.
class Packed {
 public:
  Packed();
  ~Packed();
  Packed(Packed&&) noexcept;
  Packed& operator=(Packed&&) noexcept;
  Packed(const Packed&) = delete;
  Packed& operator=(const Packed&) = delete;

  std::span<const std::byte> bytes() const;
  bool empty() const { return bytes().empty(); }

 private:
  friend struct PackAccess;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Packs a message. False with `error` (bad device name, non-finite values, a volume that is
/// not u8 or whose size does not fit IMAGE, …).
bool encode(const TransformMsg& m, Packed& out, std::string& error);
bool encode(const PositionMsg& m, Packed& out, std::string& error);
bool encode(const PointMsg& m, Packed& out, std::string& error);
bool encode(const StatusMsg& m, Packed& out, std::string& error);
bool encode(const SensorMsg& m, Packed& out, std::string& error);
/// IMAGE from a volume; index → reference is T_ref_image · v.geometry.T_space_index().
bool encode_image(const std::string& device, const volume::Volume& v,
                  const Eigen::Isometry3d& T_ref_image, std::int64_t timestamp_ns, Packed& out,
                  std::string& error);
bool encode(const ImageMsg& m, Packed& out, std::string& error);
bool encode(const Message& m, Packed& out, std::string& error);

/// The IGTL unit field for millivolts (milli- volt, built with igtl::Unit).
std::uint64_t unit_millivolt();

/// Header timestamp (seconds << 32 | fraction) ↔ nanoseconds, via the library's converters.
std::int64_t timestamp_to_ns(std::uint64_t raw);

}  // namespace sonoservo::igtl
