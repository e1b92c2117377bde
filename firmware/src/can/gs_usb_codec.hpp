// The gs_usb wire format (candleLight, CANable with candleLight firmware, and other adapters the
// Linux gs_usb driver serves): little-endian byte images of the host frame and of the control
// requests' payloads, conversions to and from CanFrame, and a bit-timing calculator. Pure: no
// libusb, no OS headers; the transport (io/gs_usb_transport.hpp) moves the bytes.
//
// Host frame (bulk endpoints): echo_id u32, can_id u32 (SocketCAN flags in the top bits),
// can_dlc u8, channel u8, flags u8, reserved u8, data[8], then a u32 hardware timestamp [µs]
// only when the device was started with the timestamp flag: 20 or 24 bytes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "can/can_frame.hpp"

namespace sonoservo::can::gs_usb {

/// SocketCAN identifier flags, as gs_usb carries them in can_id (linux/can.h).
inline constexpr std::uint32_t kEffFlag = 0x8000'0000;  ///< extended (29-bit) identifier
inline constexpr std::uint32_t kRtrFlag = 0x4000'0000;  ///< remote transmission request
inline constexpr std::uint32_t kErrFlag = 0x2000'0000;  ///< error frame (class bits in the id)
inline constexpr std::uint32_t kIdMask = 0x1FFF'FFFF;

/// echo_id of a frame received from the bus (not the echo of one we sent).
inline constexpr std::uint32_t kRxEchoId = 0xFFFF'FFFF;
/// Host frame flag: the device lost received frames before this one.
inline constexpr std::uint8_t kFrameFlagOverflow = 0x01;

inline constexpr std::size_t kHostFrameSize = 20;           ///< without timestamp [bytes]
inline constexpr std::size_t kHostFrameSizeTimestamp = 24;  ///< with hardware timestamp [bytes]

/// Vendor control requests (bRequest).
enum class Request : std::uint8_t {
  kHostFormat = 0,
  kBitTiming = 1,
  kMode = 2,
  kBerr = 3,
  kBtConst = 4,
  kDeviceConfig = 5,
  kTimestamp = 6,
  kIdentify = 7,
};

/// bmRequestType of host-to-device and device-to-host vendor requests to an interface.
inline constexpr std::uint8_t kRequestTypeOut = 0x41;
inline constexpr std::uint8_t kRequestTypeIn = 0xC1;
/// Bulk endpoints of the gs_usb interface.
inline constexpr std::uint8_t kEndpointIn = 0x81;
inline constexpr std::uint8_t kEndpointOut = 0x02;
/// HOST_FORMAT payload: the byte-order probe value (the device answers in little endian).
inline constexpr std::uint32_t kHostFormatMagic = 0x0000'BEEF;

/// MODE request: mode word values and flags.
inline constexpr std::uint32_t kModeReset = 0;
inline constexpr std::uint32_t kModeStart = 1;
inline constexpr std::uint32_t kModeFlagListenOnly = 1U << 0U;
inline constexpr std::uint32_t kModeFlagLoopBack = 1U << 1U;
inline constexpr std::uint32_t kModeFlagTripleSample = 1U << 2U;
inline constexpr std::uint32_t kModeFlagOneShot = 1U << 3U;
inline constexpr std::uint32_t kModeFlagHwTimestamp = 1U << 4U;

/// One host frame, decoded.
struct HostFrame {
  std::uint32_t echo_id = kRxEchoId;
  std::uint32_t can_id = 0;  ///< identifier | kEffFlag | kRtrFlag | kErrFlag
  std::uint8_t can_dlc = 0;
  std::uint8_t channel = 0;
  std::uint8_t flags = 0;
  std::uint8_t reserved = 0;
  std::array<std::uint8_t, 8> data{};
  bool has_timestamp = false;
  std::uint32_t timestamp_us = 0;  ///< device clock [µs], when has_timestamp
};

/// Writes `f` as 20 bytes (24 with its timestamp) into `out`; returns the size, 0 when out is
/// too small.
std::size_t pack(const HostFrame& f, std::span<std::uint8_t> out);
/// Reads a 20- or 24-byte image (longer buffers: the first 24 bytes count when `timestamps`,
/// else the first 20). nullopt when shorter than needed.
std::optional<HostFrame> unpack(std::span<const std::uint8_t> in, bool timestamps);

/// CanFrame → host frame for sending on `channel` with `echo_id`.
HostFrame to_host_frame(const CanFrame& f, std::uint32_t echo_id, std::uint8_t channel);
/// Host frame → CanFrame (error frames: error = true, id = class bits). nullopt when the
/// length or identifier is out of range.
std::optional<CanFrame> to_can_frame(const HostFrame& h);

/// DEVICE_CONFIG reply (12 bytes): icount is the number of channels minus one.
struct DeviceConfig {
  std::uint8_t icount = 0;
  std::uint32_t sw_version = 0;
  std::uint32_t hw_version = 0;
};
std::optional<DeviceConfig> decode_device_config(std::span<const std::uint8_t> in);

/// BT_CONST reply (40 bytes): the CAN clock [Hz] and the controller's bit-timing limits
/// (tseg1 = prop_seg + phase_seg1, tseg2 = phase_seg2, all in time quanta).
struct BtConst {
  std::uint32_t feature = 0;
  std::uint32_t fclk_can_hz = 0;
  std::uint32_t tseg1_min = 0;
  std::uint32_t tseg1_max = 0;
  std::uint32_t tseg2_min = 0;
  std::uint32_t tseg2_max = 0;
  std::uint32_t sjw_max = 0;
  std::uint32_t brp_min = 0;
  std::uint32_t brp_max = 0;
  std::uint32_t brp_inc = 0;
};
inline constexpr std::size_t kBtConstSize = 40;
std::optional<BtConst> decode_bt_const(std::span<const std::uint8_t> in);
/// The 40-byte image of `c` (tests, simulated devices).
std::array<std::uint8_t, kBtConstSize> encode_bt_const(const BtConst& c);

/// BITTIMING payload (20 bytes), all in time quanta except brp (clock prescaler).
struct BitTiming {
  std::uint32_t prop_seg = 0;
  std::uint32_t phase_seg1 = 0;
  std::uint32_t phase_seg2 = 0;
  std::uint32_t sjw = 0;
  std::uint32_t brp = 0;
  friend bool operator==(const BitTiming&, const BitTiming&) = default;
};
inline constexpr std::size_t kBitTimingSize = 20;
std::array<std::uint8_t, kBitTimingSize> encode_bit_timing(const BitTiming& t);

/// Time quanta per bit of `t`: 1 (sync) + prop_seg + phase_seg1 + phase_seg2.
[[nodiscard]] constexpr std::uint32_t quanta_per_bit(const BitTiming& t) {
  return 1 + t.prop_seg + t.phase_seg1 + t.phase_seg2;
}
/// Sample point of `t` [per mille of the bit time].
[[nodiscard]] constexpr std::uint32_t sample_point_permille(const BitTiming& t) {
  return 1000U * (1 + t.prop_seg + t.phase_seg1) / quanta_per_bit(t);
}

/// Sample point the calculator aims for [per mille]: 87.5 % (CiA 301 recommendation).
inline constexpr std::uint32_t kDefaultSamplePointPermille = 875;

/// Farthest a computed sample point may lie from the requested one [per mille].
inline constexpr std::uint32_t kMaxSamplePointErrorPermille = 50;

/// Bit timing for `bitrate_bps` exactly at the device's clock and limits: among the prescalers
/// that give an integral 8 … 25 quanta per bit (ISO 11898-1) within the tseg limits, the one
/// with the sample point nearest `sample_point_permille` (at most kMaxSamplePointErrorPermille
/// away); ties go to the sample point not above it, then to more quanta per bit. tseg1 is split
/// into prop_seg = tseg1 / 2 and phase_seg1 = the rest; sjw = min(sjw_max, phase_seg2, 4). nullopt
/// with `error` set when no exact setting exists.
std::optional<BitTiming> calc_bit_timing(
    const BtConst& limits, std::uint32_t bitrate_bps, std::string& error,
    std::uint32_t sample_point_permille = kDefaultSamplePointPermille);

/// MODE payload (8 bytes) and HOST_FORMAT payload (4 bytes).
std::array<std::uint8_t, 8> encode_mode(std::uint32_t mode, std::uint32_t flags);
std::array<std::uint8_t, 4> encode_host_format();

}  // namespace sonoservo::can::gs_usb
