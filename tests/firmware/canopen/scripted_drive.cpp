#include "scripted_drive.hpp"

#include <algorithm>

namespace sonoservo::canopen::test {
namespace {

constexpr std::uint32_t key(std::uint16_t index, std::uint8_t sub) {
  return (static_cast<std::uint32_t>(index) << 8) | sub;
}

std::uint32_t le32(const std::array<std::uint8_t, 8>& d, std::size_t at) {
  return static_cast<std::uint32_t>(d[at]) | (static_cast<std::uint32_t>(d[at + 1]) << 8) |
         (static_cast<std::uint32_t>(d[at + 2]) << 16) |
         (static_cast<std::uint32_t>(d[at + 3]) << 24);
}

can::CanFrame sdo_frame(std::uint8_t node, std::array<std::uint8_t, 8> b) {
  can::CanFrame f;
  f.id = 0x580U + node;
  f.len = 8;
  f.data = b;
  return f;
}

std::uint16_t state_bits(DriveState s) {
  switch (s) {
    case DriveState::kNotReadyToSwitchOn:
      return 0x0000;
    case DriveState::kSwitchOnDisabled:
      return 0x0040;
    case DriveState::kReadyToSwitchOn:
      return 0x0021;
    case DriveState::kSwitchedOn:
      return 0x0023;
    case DriveState::kOperationEnabled:
      return 0x0027;
    case DriveState::kQuickStopActive:
      return 0x0007;
    case DriveState::kFaultReactionActive:
      return 0x000F;
    case DriveState::kFault:
    case DriveState::kUnknown:
      break;
  }
  return 0x0008;
}

}  // namespace

ScriptedDrive::ScriptedDrive(std::uint8_t node_id) : node(node_id) {
  set(0x1000, 0, 0x0002'0192, 4);
  set(0x1006, 0, 0, 4);
  set(0x1017, 0, 0, 2);
  set_bytes(
      0x1008, 0,
      {'S', 'c', 'r', 'i', 'p', 't', 'e', 'd', ' ', 'd', 'r', 'i', 'v', 'e', ' ', '4', '0', '2'});
  const std::array<std::uint32_t, 4> rpdo_base{0x200, 0x300, 0x400, 0x500};
  const std::array<std::uint32_t, 4> tpdo_base{0x180, 0x280, 0x380, 0x480};
  for (std::uint16_t n = 0; n < 4; ++n) {
    set(static_cast<std::uint16_t>(0x1400 + n), 1, rpdo_base[n] + node, 4);
    set(static_cast<std::uint16_t>(0x1400 + n), 2, 0xFF, 1);
    set(static_cast<std::uint16_t>(0x1800 + n), 1, tpdo_base[n] + node, 4);
    set(static_cast<std::uint16_t>(0x1800 + n), 2, 0xFF, 1);
    for (std::uint8_t s = 0; s <= 8; ++s) {
      set(static_cast<std::uint16_t>(0x1600 + n), s, 0, s == 0 ? 1 : 4);
      set(static_cast<std::uint16_t>(0x1A00 + n), s, 0, s == 0 ? 1 : 4);
    }
  }
  set(0x6040, 0, 0, 2);
  set(0x6041, 0, 0x0040, 2);
  set(0x6060, 0, 0, 1);
  set(0x6061, 0, 0, 1);
  set(0x6064, 0, 0, 4);
  set(0x606C, 0, 0, 4);
  set(0x6071, 0, 0, 2);
  set(0x6076, 0, 1500, 4);  // rated torque 1.5 N·m
  set(0x6077, 0, 0, 2);
  set(0x607A, 0, 0, 4);
  set(0x6098, 0, 0, 1);
  set(0x607C, 0, 0, 4);
  set(0x60C2, 1, 0, 1);
  set(0x60C2, 2, 0, 1);
  set(0x60FF, 0, 0, 4);
}

void ScriptedDrive::set(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                        std::uint8_t size) {
  std::vector<std::uint8_t> b(size);
  for (std::size_t i = 0; i < size; ++i) b[i] = static_cast<std::uint8_t>(value >> (8 * i));
  od_[key(index, sub)] = b;
}

void ScriptedDrive::set_bytes(std::uint16_t index, std::uint8_t sub,
                              std::vector<std::uint8_t> bytes) {
  od_[key(index, sub)] = std::move(bytes);
}

std::uint32_t ScriptedDrive::get(std::uint16_t index, std::uint8_t sub) const {
  const auto it = od_.find(key(index, sub));
  if (it == od_.end()) return 0;
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < it->second.size() && i < 4; ++i) {
    v |= static_cast<std::uint32_t>(it->second[i]) << (8 * i);
  }
  return v;
}

bool ScriptedDrive::has(std::uint16_t index, std::uint8_t sub) const {
  return od_.count(key(index, sub)) != 0;
}

void ScriptedDrive::fault() {
  state_ = DriveState::kFault;
  statusword = static_cast<std::uint16_t>(state_bits(state_) | 0x0200U);
  set(0x6041, 0, statusword, 2);
}

void ScriptedDrive::boot(std::int64_t now_ns, FrameRing& out) {
  nmt = 0x7F;
  next_heartbeat_ns_ = now_ns;
  if (!send_bootup) return;
  can::CanFrame f;
  f.id = 0x700U + node;
  f.len = 1;
  f.data[0] = 0x00;
  out.push(f);
}

void ScriptedDrive::tick(std::int64_t now_ns, FrameRing& out) {
  const std::uint32_t period_ms = get(0x1017, 0);
  if (nmt == 0xFF || !heartbeat || period_ms == 0 || now_ns < next_heartbeat_ns_) return;
  can::CanFrame f;
  f.id = 0x700U + node;
  f.len = 1;
  f.data[0] = nmt;
  out.push(f);
  next_heartbeat_ns_ = now_ns + static_cast<std::int64_t>(period_ms) * 1'000'000;
}

void ScriptedDrive::on_frame(const can::CanFrame& f, std::int64_t now_ns, FrameRing& out) {
  if (f.id == 0x000 && f.len == 2 && (f.data[1] == 0 || f.data[1] == node)) {
    switch (f.data[0]) {
      case 0x01:
        if (nmt != 0xFF) nmt = 0x05;
        break;
      case 0x02:
        if (nmt != 0xFF) nmt = 0x04;
        break;
      case 0x80:
        if (nmt != 0xFF) nmt = 0x7F;
        break;
      case 0x81:
      case 0x82:
        boot(now_ns, out);
        break;
      default:
        break;
    }
    return;
  }
  if (f.id == 0x600U + node && (nmt == 0x7F || nmt == 0x05)) return on_sdo(f, out);
  if (nmt != 0x05) return;
  if (f.id == 0x080 && f.len == 0) return on_sync(out);
  on_rpdo(f);
}

void ScriptedDrive::on_sdo(const can::CanFrame& f, FrameRing& out) {
  if (!answer_sdo || f.len != 8) return;
  const auto& d = f.data;
  const auto index = static_cast<std::uint16_t>(d[1] | (d[2] << 8));
  const std::uint8_t sub = d[3];
  const std::uint8_t ccs = d[0] >> 5;
  auto abort = [&](std::uint32_t code) {
    std::array<std::uint8_t, 8> b{0x80, d[1], d[2], d[3]};
    for (std::size_t i = 0; i < 4; ++i) b[4 + i] = static_cast<std::uint8_t>(code >> (8 * i));
    out.push(sdo_frame(node, b));
  };
  auto reply = [&](const can::CanFrame& fr) { (void)out.push(fr); };
  auto store = [&](std::uint32_t k, const std::vector<std::uint8_t>& bytes) {
    od_[k] = bytes;
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < bytes.size() && i < 4; ++i) v |= std::uint32_t{bytes[i]} << (8 * i);
    writes.push_back(SeenWrite{static_cast<std::uint16_t>(k >> 8),
                               static_cast<std::uint8_t>(k & 0xFF), v,
                               static_cast<std::uint8_t>(bytes.size())});
  };
  if (ccs == 4) {
    aborts_received.push_back(le32(d, 4));
    return;
  }
  if (ccs == 1 || ccs == 2) {
    if (const auto it = abort_on.find(key(index, sub)); it != abort_on.end()) {
      return abort(it->second);
    }
    if (!has(index, sub) && !(ccs == 1 && index == 0x2000)) return abort(0x0602'0000);
  }
  switch (ccs) {
    case 1: {  // download initiate
      // Mapping objects may change only while their PDO is disabled (bit 31 of the COB-ID).
      const bool mapping =
          (index >= 0x1600 && index <= 0x1603) || (index >= 0x1A00 && index <= 0x1A03);
      if (mapping) {
        const auto comm = static_cast<std::uint16_t>(index - 0x200);
        if ((get(comm, 1) & 0x8000'0000U) == 0) return abort(0x0604'0043);
        if (sub != 0 && get(index, 0) != 0) return abort(0x0604'0043);
      }
      if ((d[0] & 0x02) != 0) {
        const std::size_t n = (d[0] & 0x01) != 0 ? 4U - ((d[0] >> 2) & 0x03U) : 4U;
        store(key(index, sub),
              std::vector<std::uint8_t>(d.begin() + 4, d.begin() + 4 + static_cast<long>(n)));
      } else {
        seg_download_ = true;
        seg_key_ = key(index, sub);
        seg_data_.clear();
        seg_toggle_ = false;
      }
      return reply(sdo_frame(node, {0x60, d[1], d[2], d[3]}));
    }
    case 0: {  // download segment
      const bool t = (d[0] & 0x10) != 0;
      if (!seg_download_ || t != seg_toggle_) return abort(0x0503'0000);
      const std::size_t n = 7U - ((d[0] >> 1) & 0x07U);
      seg_data_.insert(seg_data_.end(), d.begin() + 1, d.begin() + 1 + static_cast<long>(n));
      seg_toggle_ = !seg_toggle_;
      if ((d[0] & 0x01) != 0) {
        seg_download_ = false;
        store(seg_key_, seg_data_);
      }
      return reply(sdo_frame(node, {static_cast<std::uint8_t>(0x20 | (t ? 0x10 : 0))}));
    }
    case 2: {  // upload initiate
      const std::vector<std::uint8_t>& v = od_[key(index, sub)];
      if (v.size() <= 4) {
        std::array<std::uint8_t, 8> b{static_cast<std::uint8_t>(0x43 | ((4 - v.size()) << 2)), d[1],
                                      d[2], d[3]};
        std::copy(v.begin(), v.end(), b.begin() + 4);
        return reply(sdo_frame(node, b));
      }
      seg_download_ = false;
      seg_data_ = v;
      seg_offset_ = 0;
      seg_toggle_ = false;
      std::array<std::uint8_t, 8> b{0x41, d[1], d[2], d[3]};
      for (std::size_t i = 0; i < 4; ++i) b[4 + i] = static_cast<std::uint8_t>(v.size() >> (8 * i));
      return reply(sdo_frame(node, b));
    }
    case 3: {  // upload segment
      const bool t = (d[0] & 0x10) != 0;
      if (t != seg_toggle_) return abort(0x0503'0000);
      const std::size_t n = std::min<std::size_t>(7, seg_data_.size() - seg_offset_);
      const bool last = seg_offset_ + n == seg_data_.size();
      const bool send_t = wrong_toggle ? false : t;
      std::array<std::uint8_t, 8> b{
          static_cast<std::uint8_t>((send_t ? 0x10 : 0) | ((7 - n) << 1) | (last ? 1 : 0))};
      std::copy(seg_data_.begin() + static_cast<long>(seg_offset_),
                seg_data_.begin() + static_cast<long>(seg_offset_ + n), b.begin() + 1);
      seg_offset_ += n;
      seg_toggle_ = !seg_toggle_;
      return reply(sdo_frame(node, b));
    }
    default:
      return abort(0x0504'0001);
  }
}

void ScriptedDrive::on_rpdo(const can::CanFrame& f) {
  for (std::uint16_t n = 0; n < 4; ++n) {
    const std::uint32_t cob = get(static_cast<std::uint16_t>(0x1400 + n), 1);
    if ((cob & 0x8000'0000U) != 0 || (cob & 0x7FFU) != f.id) continue;
    const auto map = static_cast<std::uint16_t>(0x1600 + n);
    std::size_t at = 0;
    for (std::uint8_t s = 1; s <= get(map, 0); ++s) {
      const std::uint32_t e = get(map, s);
      const std::size_t bytes = (e & 0xFFU) / 8U;
      if (at + bytes > f.len) return;  // too short: a real drive sends EMCY 0x8210
      std::uint32_t v = 0;
      for (std::size_t i = 0; i < bytes; ++i) v |= std::uint32_t{f.data[at + i]} << (8 * i);
      set(static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>((e >> 8) & 0xFF), v,
          static_cast<std::uint8_t>(bytes));
      at += bytes;
    }
    controlwords.push_back(static_cast<std::uint16_t>(get(0x6040, 0)));
  }
}

void ScriptedDrive::step_state_machine(std::uint16_t cw) {
  const bool qs = (cw & 0x06U) == 0x02U;  // quick stop: bit 1 set, bit 2 clear
  const bool dv = (cw & 0x02U) == 0;      // disable voltage: bit 1 clear
  switch (state_) {
    case DriveState::kNotReadyToSwitchOn:
      state_ = DriveState::kSwitchOnDisabled;
      break;
    case DriveState::kSwitchOnDisabled:
      if ((cw & 0x87U) == 0x06U) state_ = DriveState::kReadyToSwitchOn;
      break;
    case DriveState::kReadyToSwitchOn:
      if (dv || qs)
        state_ = DriveState::kSwitchOnDisabled;
      else if ((cw & 0x8FU) == 0x07U || (cw & 0x8FU) == 0x0FU)
        state_ = DriveState::kSwitchedOn;
      break;
    case DriveState::kSwitchedOn:
      if (dv || qs)
        state_ = DriveState::kSwitchOnDisabled;
      else if ((cw & 0x8FU) == 0x0FU)
        state_ = DriveState::kOperationEnabled;
      else if ((cw & 0x8FU) == 0x06U)
        state_ = DriveState::kReadyToSwitchOn;
      break;
    case DriveState::kOperationEnabled:
      if (dv)
        state_ = DriveState::kSwitchOnDisabled;
      else if (qs)
        state_ = DriveState::kQuickStopActive;
      else if ((cw & 0x8FU) == 0x07U)
        state_ = DriveState::kSwitchedOn;
      else if ((cw & 0x8FU) == 0x06U)
        state_ = DriveState::kReadyToSwitchOn;
      break;
    case DriveState::kQuickStopActive:
      state_ = DriveState::kSwitchOnDisabled;  // the ramp is instantaneous here
      break;
    case DriveState::kFaultReactionActive:
      state_ = DriveState::kFault;
      break;
    case DriveState::kFault:
      if ((cw & 0x80U) != 0 && (last_sync_cw_ & 0x80U) == 0) state_ = DriveState::kSwitchOnDisabled;
      break;
    case DriveState::kUnknown:
      break;
  }
}

void ScriptedDrive::on_sync(FrameRing& out) {
  ++syncs;
  const auto cw = static_cast<std::uint16_t>(get(0x6040, 0));
  step_state_machine(cw);
  const auto mode = static_cast<std::int8_t>(get(0x6060, 0));
  set(0x6061, 0, static_cast<std::uint8_t>(mode), 1);
  std::uint16_t mode_bits = 0;
  if (state_ == DriveState::kOperationEnabled) {
    auto pos = static_cast<std::int32_t>(get(0x6064, 0));
    if (mode == 8) {
      pos = static_cast<std::int32_t>(get(0x607A, 0));
      mode_bits = 0x1400;  // CSP: bits 10 and 12 set, meaning "target followed", not "homed"
    } else if (mode == 9) {
      const auto v = static_cast<std::int32_t>(get(0x60FF, 0));
      pos += v / 1000;
      set(0x606C, 0, static_cast<std::uint32_t>(v), 4);
    } else if (mode == 10) {
      set(0x6077, 0, get(0x6071, 0), 2);
    } else if (mode == 6) {
      if ((cw & 0x10U) != 0 && (last_sync_cw_ & 0x10U) == 0) {
        homing_running_ = true;
        homing_count_ = 0;
      }
      if (homing_running_ && ++homing_count_ >= homing_cycles) {
        if (homing == HomingScript::kSucceed) {
          pos = home_counts;
          homing_running_ = false;
          mode_bits = 0x1400;
        } else if (homing == HomingScript::kError) {
          mode_bits = 0x2000;
        }
      }
      if (!homing_running_ && homing_count_ >= homing_cycles && homing == HomingScript::kSucceed) {
        mode_bits = 0x1400;
      }
    }
    set(0x6064, 0, static_cast<std::uint32_t>(pos), 4);
  }
  last_sync_cw_ = cw;
  statusword = static_cast<std::uint16_t>(state_bits(state_) | 0x0200U | mode_bits);
  set(0x6041, 0, statusword, 2);
  if (!send_tpdos) return;
  send_tpdo(0x1800, 0x180, out);
  send_tpdo(0x1801, 0x280, out);
}

void ScriptedDrive::send_tpdo(std::uint16_t comm, std::uint32_t /*base*/, FrameRing& out) {
  const std::uint32_t cob = get(comm, 1);
  const std::uint32_t type = get(comm, 2);  // synchronous every `type` SYNCs (1 … 240)
  if ((cob & 0x8000'0000U) != 0 || type < 1 || type > 240 || syncs % static_cast<int>(type) != 0) {
    return;
  }
  const auto map = static_cast<std::uint16_t>(comm + 0x200);
  can::CanFrame f;
  f.id = cob & 0x7FFU;
  for (std::uint8_t s = 1; s <= get(map, 0); ++s) {
    const std::uint32_t e = get(map, s);
    const std::size_t bytes = (e & 0xFFU) / 8U;
    const std::uint32_t v =
        get(static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>((e >> 8) & 0xFF));
    for (std::size_t i = 0; i < bytes && f.len < 8; ++i) {
      f.data[f.len++] = static_cast<std::uint8_t>(v >> (8 * i));
    }
  }
  out.push(f);
}

}  // namespace sonoservo::canopen::test
