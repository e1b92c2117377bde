#include "canopen/canopen_bus.hpp"

#include <cmath>
#include <initializer_list>
#include <string_view>

#include "canopen/cia301.hpp"
#include "canopen/pdo_config.hpp"

namespace sonoservo::canopen {
namespace {

constexpr std::int64_t kSdoPoll_ns = 100'000;  ///< start-up polling step while an SDO runs
constexpr std::int64_t kWaitPoll_ns = 1'000'000;

std::string hex32(std::uint32_t v) {
  fw::FixedText<12> t;
  t.hex(v, 8);
  return std::string(t.view());
}

/// Concatenation by appending (GCC 12 warns falsely on "literal" + std::string temporaries).
std::string cat(std::initializer_list<std::string_view> parts) {
  std::string s;
  for (const std::string_view p : parts) s.append(p);
  return s;
}

std::string joint_label(const fw::Board& b, std::size_t i) {
  return cat({"joint ", std::to_string(i), " '", b.joints[i].name.view(), "' (node ",
              std::to_string(b.joints[i].bus_node_id), ")"});
}

}  // namespace

CanopenBus::CanopenBus(const fw::Board& board, can::CanTransport& transport, BusClock& clock,
                       const CanopenOptions& options)
    : board_(&board),
      transport_(&transport),
      clock_(&clock),
      master_(board, options),
      options_(options) {
  options_.sync_divider = clamp_every(options.sync_divider);
  options_.tpdo2_every = clamp_every(options.tpdo2_every);
  for (std::size_t i = 0; i < master_.size(); ++i) {
    sdo_[i] = SdoClient(board.joints[i].bus_node_id, transport);
  }
}

void CanopenBus::drain(std::int64_t now_ns) {
  // Bounded: a few receive() calls of kMaxRxPerCycle frames (a 1 Mbit/s bus carries at most
  // about 21 frames per millisecond, so the backlog of one cycle fits in the first).
  for (int round = 0; round < 4; ++round) {
    const std::size_t n = transport_->receive(rx_);
    for (std::size_t k = 0; k < n; ++k) {
      const can::CanFrame& f = rx_[k];
      if (master_.on_frame(f, now_ns) != FrameKind::kSdo) continue;
      const std::size_t j = master_.joint_of_node(node_of(f.id));
      if (j < master_.size()) {
        if (!sdo_[j].busy()) ++counters_.sdo_unexpected;
        (void)sdo_[j].on_frame(f, now_ns);
      }
    }
    if (n < rx_.size()) break;
  }
}

void CanopenBus::begin_cycle(std::int64_t now_ns) {
  drain(now_ns);
  const can::BusState st = transport_->state();
  if ((st == can::BusState::kBusOff || st == can::BusState::kClosed) &&
      now_ns - last_restart_ns_ >= kRestartInterval_ns) {
    last_restart_ns_ = now_ns;
    ++counters_.restart_attempts;
    (void)transport_->restart();
  }
  master_.check(now_ns, st, transport_->name());
}

void CanopenBus::end_cycle(std::int64_t /*now_ns*/) {
  // With a SYNC divider the drives interpolate between SYNCs; the other cycles send nothing.
  const bool send_now = cycle_ % options_.sync_divider == 0;
  ++cycle_;
  if (!send_now) return;
  const std::size_t k = master_.build_cycle_frames(tx_);
  for (std::size_t i = 0; i < k; ++i) {
    if (!transport_->send(tx_[i])) ++counters_.tx_dropped;
  }
}

bool CanopenBus::send_nmt(NmtCommand cmd) {
  bool ok = true;
  for (std::size_t i = 0; i < master_.size(); ++i) {
    ok = transport_->send(nmt_frame(cmd, board_->joints[i].bus_node_id)) && ok;
  }
  return ok;
}

bool CanopenBus::run_sdo(SdoClient& c) {
  for (;;) {
    const std::int64_t now = clock_->now_ns();
    drain(now);
    c.poll(now);
    if (!c.busy()) return c.status() == SdoStatus::kDone;
    clock_->sleep_ns(kSdoPoll_ns);
  }
}

bool CanopenBus::wait_for(std::int64_t timeout_ns, bool (CanopenBus::*ready)() const) {
  const std::int64_t t0 = clock_->now_ns();
  for (;;) {
    const std::int64_t now = clock_->now_ns();
    drain(now);
    if ((this->*ready)()) return true;
    if (now - t0 > timeout_ns) return false;
    clock_->sleep_ns(kWaitPoll_ns);
  }
}

bool CanopenBus::all_heard() const {
  for (std::size_t i = 0; i < master_.size(); ++i) {
    if (!master_.heard(i)) return false;
  }
  return true;
}

bool CanopenBus::all_operational() const {
  for (std::size_t i = 0; i < master_.size(); ++i) {
    if (master_.drive(i).nmt_state != static_cast<std::uint8_t>(NmtState::kOperational)) {
      return false;
    }
  }
  return true;
}

bool CanopenBus::all_have_tpdo() const {
  for (std::size_t i = 0; i < master_.size(); ++i) {
    if (!master_.drive(i).has_tpdo1 || !master_.drive(i).has_tpdo2) return false;
  }
  return true;
}

bool CanopenBus::configure(std::size_t i, std::string& error) {
  const fw::CanopenConfig& co = board_->canopen;
  SdoClient& c = sdo_[i];
  const std::string who = joint_label(*board_, i);

  c.start_upload(kDeviceTypeIndex, 0, clock_->now_ns(), co.sdo_timeout_ns);
  if (!run_sdo(c)) {
    error = cat({"canopen: ", who, ": ", c.message()});
    return false;
  }
  if ((c.data_u32() & 0xFFFFU) != kProfile402) {
    warnings_ += cat({who, ": device type ", hex32(c.data_u32()),
                      " is not a CiA 402 drive (low word 0x0192 expected)\n"});
  }
  c.start_upload(kRatedTorqueIndex, 0, clock_->now_ns(), co.sdo_timeout_ns);
  const bool torque_read = run_sdo(c);
  const bool is_torque = board_->joints[i].drive_mode == fw::DriveMode::kTorque;
  if (torque_read && c.data_u32() > 0) {
    master_.set_rated_torque(i, c.data_u32());
  } else {
    const std::string why = torque_read ? std::string("6076h reads 0") : std::string(c.message());
    if (is_torque) {
      error = cat({"canopen: ", who, ": the rated torque 6076h is needed in torque mode: ", why});
      return false;
    }
    warnings_ += cat({who, ": no rated torque (", why, "): effort feedback reads 0\n"});
  }

  const DriveConfigPlan plan = build_drive_config(*board_, i, options_);
  for (std::size_t k = 0; k < plan.count; ++k) {
    const SdoWrite& w = plan.writes[k];
    std::array<std::uint8_t, 4> bytes{};
    for (std::size_t b = 0; b < 4; ++b) bytes[b] = static_cast<std::uint8_t>(w.value >> (8 * b));
    c.start_download(w.index, w.sub, std::span<const std::uint8_t>(bytes.data(), w.size),
                     clock_->now_ns(), co.sdo_timeout_ns);
    if (run_sdo(c)) continue;
    if (w.optional && c.status() == SdoStatus::kAborted) {
      warnings_ += cat({who, ": optional ", c.message(), "\n"});
      continue;
    }
    error = cat({"canopen: ", who, ": ", c.message()});
    return false;
  }
  return true;
}

bool CanopenBus::init(std::string& error) {
  const fw::CanopenConfig& co = board_->canopen;
  const std::size_t n = master_.size();
  if (n == 0) {
    error = "canopen: the board has no joints";
    return false;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t node = board_->joints[i].bus_node_id;
    if (node < kMinNodeId || node > kMaxNodeId || master_.joint_of_node(node) != i) {
      error = cat({"canopen: ", joint_label(*board_, i), ": node id must be 1 … 127 and unique"});
      return false;
    }
  }
  // The drives' heartbeat must come several times within the consumer's watchdog.
  if (co.heartbeat_producer_ns < 1'000'000 ||
      co.heartbeat_producer_ns * 2 > board_->watchdogs.drive_heartbeat_ns) {
    error = cat({"canopen: heartbeat_producer (", std::to_string(co.heartbeat_producer_ns / 1000),
                 " us) must be at least 1 ms and at most half of watchdogs.drive_heartbeat (",
                 std::to_string(board_->watchdogs.drive_heartbeat_ns / 1000), " us)"});
    return false;
  }
  if (transport_->state() == can::BusState::kClosed) {
    error = cat({"canopen: ", transport_->name(), " is not open"});
    return false;
  }
  warnings_.clear();
  const BusLoad load = estimate_bus_load(*board_, options_);
  if (load.fraction() > 0.8) {
    warnings_ +=
        cat({"canopen: cyclic bus load ", std::to_string(std::lround(100 * load.fraction())),
             " % at worst-case stuffing (", std::to_string(std::lround(load.bits_per_sync)), " of ",
             std::to_string(std::lround(load.capacity_bits)),
             " bit times per SYNC): use a SYNC divider, a slower TPDO2 or a faster bus\n"});
  }
  drain(clock_->now_ns());
  master_.forget_heartbeats();
  for (std::size_t i = 0; i < n; ++i) {
    (void)transport_->send(
        nmt_frame(NmtCommand::kResetCommunication, board_->joints[i].bus_node_id));
  }
  if (!wait_for(co.boot_timeout_ns, &CanopenBus::all_heard)) {
    error = cat({"canopen: no boot-up within ", std::to_string(co.boot_timeout_ns / 1'000'000),
                 " ms from"});
    for (std::size_t i = 0; i < n; ++i) {
      if (!master_.heard(i)) error += cat({" ", joint_label(*board_, i)});
    }
    error += cat({" on ", transport_->name()});
    return false;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!configure(i, error)) return false;
  }
  for (std::size_t i = 0; i < n; ++i) {
    (void)transport_->send(nmt_frame(NmtCommand::kStart, board_->joints[i].bus_node_id));
  }
  if (!wait_for(co.boot_timeout_ns, &CanopenBus::all_operational)) {
    error = "canopen: not operational after NMT start:";
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t s = master_.drive(i).nmt_state;
      if (s != static_cast<std::uint8_t>(NmtState::kOperational)) {
        error += cat({" ", joint_label(*board_, i), " is ", nmt_state_name(s)});
      }
    }
    return false;
  }
  // First feedback: SYNC (with disabled-state RPDOs) until every drive has sent both TPDOs,
  // so that read() is valid from the first cycle.
  const std::int64_t t0 = clock_->now_ns();
  for (;;) {
    const std::int64_t now = clock_->now_ns();
    drain(now);
    if (all_have_tpdo()) break;
    if (now - t0 > co.boot_timeout_ns) {
      error = "canopen: no TPDO after SYNC from";
      for (std::size_t i = 0; i < n; ++i) {
        if (!master_.drive(i).has_tpdo1 || !master_.drive(i).has_tpdo2) {
          error += cat({" ", joint_label(*board_, i)});
        }
      }
      return false;
    }
    end_cycle(now);
    clock_->sleep_ns(board_->period_ns);  // with a divider: SYNC every sync_divider periods
  }
  master_.start_watching(clock_->now_ns());
  return true;
}

}  // namespace sonoservo::canopen
