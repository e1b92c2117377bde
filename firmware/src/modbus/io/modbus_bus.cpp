// ModbusBus: start-up and the controller (real-time) side. The worker thread is in
// modbus_worker.cpp.
#include "modbus/io/modbus_bus.hpp"

#include <pthread.h>
#include <sched.h>

#include "modbus/io/modbus_worker.hpp"
#include "sonoservo/protocol/types.hpp"
#include "sonoservo/protocol_io/errno_text.hpp"

namespace sonoservo::fw {

namespace {

using modbus::DriveStatus;
namespace status_bits = modbus::status_bits;

constexpr std::uint32_t bit(protocol::FaultCode c) {
  return 1U << static_cast<unsigned>(c);
}

}  // namespace

ModbusBus::ModbusBus(const Board& board, int io_priority)
    : board_(board),
      io_priority_(io_priority),
      n_(board.n_joints),
      round_period_ns_(board.period_ns *
                       static_cast<std::int64_t>(
                           board.modbus.rate_divider == 0 ? 1U : board.modbus.rate_divider)),
      w_(std::make_unique<Worker>(board.modbus)) {
  alive_.fill(true);
}

ModbusBus::~ModbusBus() {
  stop();
}

bool ModbusBus::init(std::string& error) {
  if (running_.load()) return true;
  if (n_ == 0 || n_ > kMaxJoints) {
    error = "modbus: board has no joints";
    return false;
  }
  modbus::MessageText msg;
  if (!w_->link.open(msg)) {
    error = std::string(msg.view());
    return false;
  }
  for (std::size_t i = 0; i < n_; ++i) {
    const std::uint8_t unit = board_.joints[i].bus_node_id;
    if (unit == 0 || unit > 247) {
      error = "modbus: joint " + std::to_string(i) + " has unit id " + std::to_string(unit) +
              " (1..247)";
      w_->link.close();
      return false;
    }
    modbus::StatusRegisters sregs{};
    if (w_->link.read_status(unit, sregs, msg) != modbus::LinkError::kNone) {
      error = std::string(msg.view());
      w_->link.close();
      return false;
    }
    const DriveStatus st = modbus::decode_status(sregs, board_.modbus.word_order);
    fb_.joint[i].status = st;
    fb_.joint[i].fresh = 1;
    // Power off, holding where the drive is.
    modbus::DriveCommand c;
    c.mode = modbus::mode_code(board_.joints[i].drive_mode);
    c.target_position_counts = st.actual_position_counts;
    if (w_->link.write_command(unit, modbus::encode_command(c, board_.modbus.word_order), msg) !=
        modbus::LinkError::kNone) {
      error = std::string(msg.view());
      w_->link.close();
      return false;
    }
  }
  fb_.connected = true;
  feedback_.publish(fb_);
  commands_.publish(cmd_);
  running_.store(true);
  // The worker starts from a copy made here: fb_ belongs to the controller from now on.
  worker_ = std::thread([this, initial = fb_] { worker_main(initial); });
  // Set from here, not by the worker, so that a refusal can be reported. Until then the worker
  // runs with the creating thread's policy, for the few microseconds this takes.
  warning_.clear();
  io_refused_ = false;
  sched_param sp{};
  int policy = SCHED_OTHER;
  if (io_priority_ > 0) {
    policy = SCHED_FIFO;
    sp.sched_priority = io_priority_;
  }
  const int rc = pthread_setschedparam(worker_.native_handle(), policy, &sp);
  if (rc != 0) {
    io_refused_ = io_priority_ > 0;
    warning_ = "modbus: cannot run the I/O worker at " +
               (io_priority_ > 0 ? "SCHED_FIFO priority " + std::to_string(io_priority_)
                                 : std::string("SCHED_OTHER")) +
               " (" + protocol_io::errno_text(rc) + ")";
    sp.sched_priority = 0;
    if (io_priority_ > 0 && pthread_setschedparam(worker_.native_handle(), SCHED_OTHER, &sp) == 0) {
      warning_ += "; it runs SCHED_OTHER and may miss the drive heartbeat on a busy computer";
    } else {
      warning_ += "; it keeps the policy of the thread that started it";
    }
  }
  return true;
}

void ModbusBus::stop() {
  running_.store(false);
  if (worker_.joinable()) worker_.join();
  w_->link.close();
}

void ModbusBus::enable() {
  bool faulted = false;
  for (std::size_t i = 0; i < n_; ++i) {
    faulted = faulted || (fb_.joint[i].status.status & status_bits::kFault) != 0;
  }
  // A first enable(), or one while a drive shows a fault (a new reset attempt once the last
  // one has had a round to show its effect); otherwise enabling is already under way.
  if (cmd_.enable && !(faulted && fb_.round > enable_round_)) return;
  if (!cmd_.enable) cmd_.valid = false;
  cmd_.enable = true;
  ++cmd_.enable_count;
  enable_round_ = fb_.round + 1;
  commands_.publish(cmd_);
}

void ModbusBus::reset_faults() {
  ++cmd_.enable_count;  // the worker sends a faulted drive one fault-reset edge
  commands_.publish(cmd_);
}

void ModbusBus::disable() {
  cmd_.enable = false;
  cmd_.valid = false;
  commands_.publish(cmd_);
}

bool ModbusBus::enabled() const {
  if (!cmd_.enable || !fb_.connected || fb_.round <= enable_round_) return false;
  for (std::size_t i = 0; i < n_; ++i) {
    const std::uint16_t s = fb_.joint[i].status.status;
    if ((s & status_bits::kEnabled) == 0 || (s & status_bits::kFault) != 0 || !alive_[i]) {
      return false;
    }
  }
  return true;
}

void ModbusBus::read(std::span<JointFeedback> out) {
  for (std::size_t i = 0; i < out.size() && i < n_; ++i) {
    const JointConfig& j = board_.joints[i];
    const DriveStatus& st = fb_.joint[i].status;
    out[i].position = modbus::counts_to_ju(j, st.actual_position_counts);
    out[i].velocity = modbus::counts_to_ju(j, st.actual_velocity_counts_s);
    out[i].effort = modbus::permille_to_effort(j, st.actual_torque_permille);
    out[i].fault = (st.status & status_bits::kFault) != 0;
    out[i].alive = alive_[i];
  }
}

void ModbusBus::write(std::span<const JointCommand> cmds) {
  if (!enabled()) return;
  for (std::size_t i = 0; i < cmds.size() && i < n_; ++i) {
    const JointConfig& j = board_.joints[i];
    auto& c = cmd_.joint[i];
    c.position_counts = modbus::ju_to_counts(j, cmds[i].position);
    c.velocity_counts_s = modbus::ju_to_counts(j, cmds[i].velocity);
    c.torque_permille = modbus::effort_to_permille(j, cmds[i].effort);
  }
  cmd_.valid = true;
}

void ModbusBus::begin_cycle(std::int64_t now_ns) {
  feedback_.fetch(fb_);
  for (std::size_t i = 0; i < n_; ++i) {
    if (first_cycle_ || fb_.joint[i].fresh != seen_fresh_[i]) {
      seen_fresh_[i] = fb_.joint[i].fresh;
      fresh_ns_[i] = now_ns;
    }
    age_ns_[i] = now_ns - fresh_ns_[i];
    alive_[i] = age_ns_[i] <= board_.watchdogs.drive_heartbeat_ns;
  }
  first_cycle_ = false;
  update_faults(now_ns);
}

void ModbusBus::end_cycle(std::int64_t /*now_ns*/) {
  commands_.publish(cmd_);
}

void ModbusBus::update_faults(std::int64_t /*now_ns*/) {
  fault_bits_ = 0;
  fault_joint_ = 0xFF;
  message_.clear();
  const auto note = [this](std::uint8_t joint) {
    if (fault_joint_ == 0xFF) fault_joint_ = joint;
  };
  const auto prefix = [this](std::size_t i) {
    message_.add("modbus ").add(board_.modbus.device.view()).add(" joint ");
    message_.dec(static_cast<std::int64_t>(i)).add(" (unit ");
    message_.dec(board_.joints[i].bus_node_id).add("): ");
  };
  if (!fb_.error.empty() || !fb_.connected) {
    fault_bits_ |= bit(protocol::FaultCode::kBusError);
    note(fb_.error_joint == 0xFF ? 0 : fb_.error_joint);
    if (!fb_.error.empty()) {
      message_.add(fb_.error.view());
    } else {
      message_.add("modbus ").add(board_.modbus.device.view()).add(": not connected");
    }
  }
  for (std::size_t i = 0; i < n_; ++i) {
    const DriveStatus& st = fb_.joint[i].status;
    if ((st.status & status_bits::kFault) == 0) continue;
    fault_bits_ |= bit(protocol::FaultCode::kDriveFault);
    note(static_cast<std::uint8_t>(i));
    if (message_.empty()) {
      prefix(i);
      message_.add("drive fault, code ").hex(st.fault_code, 4);
    }
  }
  for (std::size_t i = 0; i < n_; ++i) {
    if (alive_[i]) continue;
    fault_bits_ |= bit(protocol::FaultCode::kDriveHeartbeat);
    note(static_cast<std::uint8_t>(i));
    if (message_.empty()) {
      prefix(i);
      message_.add("no feedback for ").dec(age_ns_[i] / 1'000'000).add(" ms");
      message_.add(" (heartbeat ");
      message_.dec(board_.watchdogs.drive_heartbeat_ns / 1'000'000).add(" ms)");
    }
  }
}

modbus::ModbusCounters ModbusBus::counters() const {
  modbus::ModbusCounters c;
  c.rounds = w_->rounds.load(std::memory_order_relaxed);
  c.timeouts = w_->timeouts.load(std::memory_order_relaxed);
  c.exceptions = w_->exceptions.load(std::memory_order_relaxed);
  c.protocol_errors = w_->protocol_errors.load(std::memory_order_relaxed);
  c.disconnects = w_->disconnects.load(std::memory_order_relaxed);
  c.reconnects = w_->reconnects.load(std::memory_order_relaxed);
  c.reconnect_attempts = w_->reconnect_attempts.load(std::memory_order_relaxed);
  c.round_p50_ns = w_->round_p50_ns.load(std::memory_order_relaxed);
  c.round_max_ns = w_->round_max_ns.load(std::memory_order_relaxed);
  return c;
}

std::int64_t ModbusBus::feedback_age_ns(std::size_t i) const {
  return i < n_ ? age_ns_[i] : 0;
}

modbus::DriveStatus ModbusBus::drive_status(std::size_t i) const {
  return i < n_ ? fb_.joint[i].status : modbus::DriveStatus{};
}

}  // namespace sonoservo::fw
