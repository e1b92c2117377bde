#include "can/gs_usb_codec.hpp"

#include <algorithm>
#include <cstdlib>

namespace sonoservo::can::gs_usb {
namespace {

void put_u32(std::uint32_t v, std::uint8_t* out) {
  for (std::size_t i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(v >> (8U * i));
}

std::uint32_t get_u32(const std::uint8_t* in) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(in[i]) << (8U * i);
  return v;
}

/// ISO 11898-1 nominal bit time of classic CAN [time quanta].
constexpr std::uint32_t kMinQuanta = 8;
constexpr std::uint32_t kMaxQuanta = 25;
/// Upper bound on the SJW we pick [time quanta]: enough resynchronisation for 87.5 %.
constexpr std::uint32_t kSjwCap = 4;

}  // namespace

std::size_t pack(const HostFrame& f, std::span<std::uint8_t> out) {
  const std::size_t size = f.has_timestamp ? kHostFrameSizeTimestamp : kHostFrameSize;
  if (out.size() < size) return 0;
  put_u32(f.echo_id, &out[0]);
  put_u32(f.can_id, &out[4]);
  out[8] = f.can_dlc;
  out[9] = f.channel;
  out[10] = f.flags;
  out[11] = f.reserved;
  for (std::size_t i = 0; i < 8; ++i) out[12 + i] = f.data[i];
  if (f.has_timestamp) put_u32(f.timestamp_us, &out[20]);
  return size;
}

std::optional<HostFrame> unpack(std::span<const std::uint8_t> in, bool timestamps) {
  const std::size_t size = timestamps ? kHostFrameSizeTimestamp : kHostFrameSize;
  if (in.size() < size) return std::nullopt;
  HostFrame f;
  f.echo_id = get_u32(&in[0]);
  f.can_id = get_u32(&in[4]);
  f.can_dlc = in[8];
  f.channel = in[9];
  f.flags = in[10];
  f.reserved = in[11];
  for (std::size_t i = 0; i < 8; ++i) f.data[i] = in[12 + i];
  if (timestamps) {
    f.has_timestamp = true;
    f.timestamp_us = get_u32(&in[20]);
  }
  return f;
}

HostFrame to_host_frame(const CanFrame& f, std::uint32_t echo_id, std::uint8_t channel) {
  HostFrame h;
  h.echo_id = echo_id;
  h.can_id = f.id & kIdMask;
  if (f.extended) h.can_id |= kEffFlag;
  if (f.rtr) h.can_id |= kRtrFlag;
  if (f.error) h.can_id |= kErrFlag;
  h.can_dlc = f.len;
  h.channel = channel;
  if (!f.rtr) h.data = f.data;
  return h;
}

std::optional<CanFrame> to_can_frame(const HostFrame& h) {
  CanFrame f;
  f.error = (h.can_id & kErrFlag) != 0;
  f.extended = !f.error && (h.can_id & kEffFlag) != 0;
  f.rtr = !f.error && (h.can_id & kRtrFlag) != 0;
  f.id = h.can_id & kIdMask;
  if (h.can_dlc > 8) return std::nullopt;
  f.len = h.can_dlc;
  if (!f.error && !valid(f)) return std::nullopt;
  if (!f.rtr) {
    for (std::size_t i = 0; i < f.len; ++i) f.data[i] = h.data[i];
  }
  return f;
}

std::optional<DeviceConfig> decode_device_config(std::span<const std::uint8_t> in) {
  if (in.size() < 12) return std::nullopt;
  DeviceConfig c;
  c.icount = in[3];
  c.sw_version = get_u32(&in[4]);
  c.hw_version = get_u32(&in[8]);
  return c;
}

std::optional<BtConst> decode_bt_const(std::span<const std::uint8_t> in) {
  if (in.size() < kBtConstSize) return std::nullopt;
  BtConst c;
  c.feature = get_u32(&in[0]);
  c.fclk_can_hz = get_u32(&in[4]);
  c.tseg1_min = get_u32(&in[8]);
  c.tseg1_max = get_u32(&in[12]);
  c.tseg2_min = get_u32(&in[16]);
  c.tseg2_max = get_u32(&in[20]);
  c.sjw_max = get_u32(&in[24]);
  c.brp_min = get_u32(&in[28]);
  c.brp_max = get_u32(&in[32]);
  c.brp_inc = get_u32(&in[36]);
  return c;
}

std::array<std::uint8_t, kBtConstSize> encode_bt_const(const BtConst& c) {
  std::array<std::uint8_t, kBtConstSize> out{};
  const std::array<std::uint32_t, 10> words = {c.feature,   c.fclk_can_hz, c.tseg1_min, c.tseg1_max,
                                               c.tseg2_min, c.tseg2_max,   c.sjw_max,   c.brp_min,
                                               c.brp_max,   c.brp_inc};
  for (std::size_t i = 0; i < words.size(); ++i) put_u32(words[i], &out[4 * i]);
  return out;
}

std::array<std::uint8_t, kBitTimingSize> encode_bit_timing(const BitTiming& t) {
  std::array<std::uint8_t, kBitTimingSize> out{};
  put_u32(t.prop_seg, &out[0]);
  put_u32(t.phase_seg1, &out[4]);
  put_u32(t.phase_seg2, &out[8]);
  put_u32(t.sjw, &out[12]);
  put_u32(t.brp, &out[16]);
  return out;
}

std::array<std::uint8_t, 8> encode_mode(std::uint32_t mode, std::uint32_t flags) {
  std::array<std::uint8_t, 8> out{};
  put_u32(mode, &out[0]);
  put_u32(flags, &out[4]);
  return out;
}

std::array<std::uint8_t, 4> encode_host_format() {
  std::array<std::uint8_t, 4> out{};
  put_u32(kHostFormatMagic, &out[0]);
  return out;
}

std::optional<BitTiming> calc_bit_timing(const BtConst& limits, std::uint32_t bitrate_bps,
                                         std::string& error, std::uint32_t sample_point_permille) {
  if (bitrate_bps == 0 || limits.fclk_can_hz == 0) {
    error = "bit timing: bit rate and CAN clock must be positive";
    return std::nullopt;
  }
  const std::uint32_t brp_step = limits.brp_inc == 0 ? 1 : limits.brp_inc;
  const std::uint32_t brp_first = limits.brp_min == 0 ? 1 : limits.brp_min;
  std::optional<BitTiming> best;
  long best_error = 0;
  bool best_above = false;
  for (std::uint64_t brp = brp_first; brp <= limits.brp_max; brp += brp_step) {
    const std::uint64_t per_bit = brp * bitrate_bps;
    if (limits.fclk_can_hz % per_bit != 0) continue;
    const auto quanta = static_cast<std::uint32_t>(limits.fclk_can_hz / per_bit);
    if (quanta < kMinQuanta) break;  // larger prescalers give fewer quanta still
    if (quanta > kMaxQuanta) continue;
    for (std::uint32_t tseg2 = limits.tseg2_min; tseg2 <= limits.tseg2_max; ++tseg2) {
      if (tseg2 == 0 || tseg2 + 1 >= quanta) continue;
      const std::uint32_t tseg1 = quanta - 1 - tseg2;
      if (tseg1 < limits.tseg1_min || tseg1 > limits.tseg1_max || tseg1 == 0) continue;
      const long sp = static_cast<long>(1000U * (1 + tseg1) / quanta);
      const long err = std::labs(sp - static_cast<long>(sample_point_permille));
      const bool above = sp > static_cast<long>(sample_point_permille);
      if (err > static_cast<long>(kMaxSamplePointErrorPermille)) continue;
      // Candidates come in order of falling quanta per bit, so only a strictly better
      // error (or the same error not above the target) replaces the best.
      if (best && (err > best_error || (err == best_error && (above || !best_above)))) continue;
      BitTiming t;
      t.prop_seg = tseg1 / 2;
      t.phase_seg1 = tseg1 - t.prop_seg;
      t.phase_seg2 = tseg2;
      t.sjw = std::min({limits.sjw_max == 0 ? 1U : limits.sjw_max, tseg2, kSjwCap});
      t.brp = static_cast<std::uint32_t>(brp);
      best = t;
      best_error = err;
      best_above = above;
    }
  }
  if (!best) {
    error = "bit timing: no exact setting for " + std::to_string(bitrate_bps) + " bit/s at a " +
            std::to_string(limits.fclk_can_hz) + " Hz CAN clock (8 to 25 quanta per bit, brp " +
            std::to_string(limits.brp_min) + " to " + std::to_string(limits.brp_max) +
            ", sample point within 5 % of " + std::to_string(sample_point_permille / 10U) + "." +
            std::to_string(sample_point_permille % 10U) + " %)";
  }
  return best;
}

}  // namespace sonoservo::can::gs_usb
