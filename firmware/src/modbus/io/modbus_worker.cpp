// ModbusBus's I/O worker thread: rounds of (write command block, read status block) per joint,
// at most one round every rate_divider · period, reconnection after a lost connection, and the
// counters. May block in libmodbus up to the response timeout; its scheduling policy is set by
// ModbusBus::init().
#include "modbus/io/modbus_worker.hpp"

#include <time.h>

#include <algorithm>

namespace sonoservo::fw {

namespace {

using modbus::LinkError;
namespace control_bits = modbus::control_bits;
namespace status_bits = modbus::status_bits;

timespec to_timespec(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}

void sleep_until_ns(std::int64_t t_ns) {
  const timespec ts = to_timespec(t_ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

void append_retry(FixedText<160>& m, std::int64_t reconnect_ns) {
  m.add("; reconnecting every ").dec(reconnect_ns / 1'000'000).add(" ms");
}

}  // namespace

std::int64_t modbus_monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

modbus::CommandRegisters ModbusBus::build_command(std::size_t i, const modbus::FeedbackSnapshot& fb,
                                                  const modbus::CommandSnapshot& cmd) {
  const modbus::DriveStatus& st = fb.joint[i].status;
  Worker::Joint& wj = w_->joint[i];
  modbus::DriveCommand c;
  c.mode = modbus::mode_code(board_.joints[i].drive_mode);
  if (!cmd.enable) {
    // Powered off: the target follows the drive, so enabling starts where the joint is.
    c.target_position_counts = st.actual_position_counts;
    wj.holding = false;
    // reset_faults() while off: one fault-reset edge to a faulted drive, power stays off.
    if (cmd.enable_count != wj.enable_count && !wj.reset_last_round &&
        (st.status & status_bits::kFault) != 0) {
      c.control |= control_bits::kFaultReset;
    }
    wj.enable_count = cmd.enable_count;
    wj.reset_last_round = (c.control & control_bits::kFaultReset) != 0;
  } else {
    c.control = control_bits::kEnable;
    if (cmd.enable_count != wj.enable_count && !wj.reset_last_round) {
      // A new enable(): reset a faulted drive (high this round, low the next: a rising edge
      // even when enable() comes every cycle).
      wj.enable_count = cmd.enable_count;
      wj.holding = false;
      if ((st.status & status_bits::kFault) != 0) c.control |= control_bits::kFaultReset;
    }
    wj.reset_last_round = (c.control & control_bits::kFaultReset) != 0;
    if (cmd.valid) {
      c.target_position_counts = cmd.joint[i].position_counts;
      c.target_velocity_counts_s = cmd.joint[i].velocity_counts_s;
      c.target_torque_permille = cmd.joint[i].torque_permille;
    } else {
      if (!wj.holding) {
        wj.hold_counts = st.actual_position_counts;
        wj.holding = true;
      }
      c.target_position_counts = wj.hold_counts;
    }
  }
  return modbus::encode_command(c, board_.modbus.word_order);
}

void ModbusBus::worker_round(modbus::FeedbackSnapshot& fb, const modbus::CommandSnapshot& cmd) {
  modbus::MessageText msg;
  bool all_ok = true;
  bool any_answer = false;  // some drive answered (data or an exception)
  const WordOrder order = board_.modbus.word_order;
  for (std::size_t i = 0; i < n_; ++i) {
    const std::uint8_t unit = board_.joints[i].bus_node_id;
    LinkError e = w_->link.write_command(unit, build_command(i, fb, cmd), msg);
    modbus::StatusRegisters sregs{};
    if (e == LinkError::kNone) e = w_->link.read_status(unit, sregs, msg);
    if (e == LinkError::kNone) {
      fb.joint[i].status = modbus::decode_status(sregs, order);
      ++fb.joint[i].fresh;
      fb.joint[i].link_error = false;
      any_answer = true;
      continue;
    }
    fb.joint[i].link_error = true;
    if (e != LinkError::kTimeout) any_answer = true;
    const bool first_error = all_ok;
    if (first_error) {
      fb.error = msg;
      fb.error_joint = static_cast<std::uint8_t>(i);
    }
    all_ok = false;
    switch (e) {
      case LinkError::kTimeout:
        w_->timeouts.fetch_add(1, std::memory_order_relaxed);
        break;
      case LinkError::kException:
        w_->exceptions.fetch_add(1, std::memory_order_relaxed);
        break;
      case LinkError::kProtocol:
      case LinkError::kNone:
        w_->protocol_errors.fetch_add(1, std::memory_order_relaxed);
        break;
      case LinkError::kDisconnect:
        w_->disconnects.fetch_add(1, std::memory_order_relaxed);
        w_->link.close();
        fb.connected = false;
        w_->next_connect_ns = modbus_monotonic_ns() + board_.modbus.reconnect_ns;
        w_->silent_rounds = 0;
        if (fb.error_joint == i) append_retry(fb.error, board_.modbus.reconnect_ns);
        for (std::size_t k = i; k < n_; ++k) fb.joint[k].link_error = true;
        return;
    }
    // The loop learns of the first failure now, not after the rest of the round (whose other
    // requests may time out too): the fault comes within the timeout, not a multiple of it.
    if (first_error) feedback_.publish(fb);
  }
  if (all_ok) {
    fb.error.clear();
    fb.error_joint = 0xFF;
  }
  // Nobody answered at all (only timeouts), several rounds running: the peer (or a gateway in
  // front of the drives) hangs with the connection still open. Start over with a new one.
  w_->silent_rounds = any_answer ? 0 : w_->silent_rounds + 1;
  if (w_->silent_rounds >= Worker::kSilentRoundsBeforeReconnect) {
    w_->silent_rounds = 0;
    w_->disconnects.fetch_add(1, std::memory_order_relaxed);
    w_->link.close();
    fb.connected = false;
    w_->next_connect_ns = modbus_monotonic_ns() + board_.modbus.reconnect_ns;
    fb.error.add("; no drive answers, reconnecting every ")
        .dec(board_.modbus.reconnect_ns / 1'000'000)
        .add(" ms");
  }
}

void ModbusBus::worker_main(modbus::FeedbackSnapshot fb) {
  modbus::CommandSnapshot cmd{};
  std::int64_t next_round_ns = modbus_monotonic_ns();
  while (running_.load(std::memory_order_relaxed)) {
    commands_.fetch(cmd);
    const std::int64_t t0 = modbus_monotonic_ns();
    if (!w_->link.is_open()) {
      if (t0 >= w_->next_connect_ns) {
        w_->reconnect_attempts.fetch_add(1, std::memory_order_relaxed);
        modbus::MessageText msg;
        if (w_->link.open(msg)) {
          w_->reconnects.fetch_add(1, std::memory_order_relaxed);
          fb.connected = true;  // the error stays until a round succeeds
        } else {
          fb.error = msg;
          fb.error_joint = 0xFF;
          append_retry(fb.error, board_.modbus.reconnect_ns);
          w_->next_connect_ns = t0 + board_.modbus.reconnect_ns;
        }
      }
      if (!w_->link.is_open()) {
        fb.round++;
        feedback_.publish(fb);
        sleep_until_ns(std::min(w_->next_connect_ns, t0 + round_period_ns_));
        continue;
      }
    }
    worker_round(fb, cmd);
    const std::int64_t t1 = modbus_monotonic_ns();
    fb.round++;
    feedback_.publish(fb);
    if (fb.error.empty()) {
      w_->stats.add(t1 - t0);
      w_->rounds.fetch_add(1, std::memory_order_relaxed);
      w_->round_max_ns.store(w_->stats.max_ns(), std::memory_order_relaxed);
      w_->round_p50_ns.store(w_->stats.median_ns(), std::memory_order_relaxed);
    }
    next_round_ns += round_period_ns_;
    const std::int64_t now = modbus_monotonic_ns();
    if (next_round_ns < now) next_round_ns = now;  // late: start the next one at once
    sleep_until_ns(next_round_ns);
  }
}

}  // namespace sonoservo::fw
