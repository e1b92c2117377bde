#include "bus/sim_bus.hpp"

#include "sonoservo/protocol/types.hpp"

namespace sonoservo::fw {

SimBus::SimBus(const Board& board, const JointVector& q0, int enable_cycles)
    : n_(board.n_joints), sim_(sim_config_from_board(board)), enable_cycles_(enable_cycles) {
  for (std::size_t i = 0; i < n_; ++i) mode_[i] = board.joints[i].drive_mode;
  sim_.reset(q0);
}

bool SimBus::init(std::string& /*error*/) {
  return true;
}

void SimBus::enable() {
  if (!enabled_ && enabling_left_ < 0) enabling_left_ = enable_cycles_;
}

void SimBus::disable() {
  enabled_ = false;
  enabling_left_ = -1;
  for (std::size_t i = 0; i < n_; ++i) {
    if (mode_[i] == DriveMode::kTorque) sim_.command_effort(i, 0.0);
  }
}

void SimBus::read(std::span<JointFeedback> out) {
  for (std::size_t i = 0; i < out.size() && i < n_; ++i) {
    const SimReading r = sim_.read(i);
    out[i] = JointFeedback{r.position, r.velocity, r.effort, r.fault, r.alive};
  }
}

void SimBus::write(std::span<const JointCommand> cmds) {
  if (!enabled_) return;
  for (std::size_t i = 0; i < cmds.size() && i < n_; ++i) {
    if (mode_[i] == DriveMode::kTorque) {
      sim_.command_effort(i, cmds[i].effort);
    } else {
      sim_.command_position(i, cmds[i].position, cmds[i].velocity);
    }
  }
}

std::uint32_t SimBus::fault_bits() const {
  std::uint32_t bits = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const SimReading r = sim_.read(i);
    if (r.fault) bits |= 1U << static_cast<unsigned>(protocol::FaultCode::kDriveFault);
    if (!r.alive) bits |= 1U << static_cast<unsigned>(protocol::FaultCode::kDriveHeartbeat);
  }
  return bits;
}

std::uint8_t SimBus::fault_joint() const {
  for (std::size_t i = 0; i < n_; ++i) {
    const SimReading r = sim_.read(i);
    if (r.fault || !r.alive) return static_cast<std::uint8_t>(i);
  }
  return 0xFF;
}

void SimBus::advance(std::int64_t dt_ns) {
  if (enabling_left_ >= 0 && --enabling_left_ < 0) enabled_ = true;
  if (!enabled_) {
    // Unpowered: torque drives produce nothing; position drives are told to stay put.
    for (std::size_t i = 0; i < n_; ++i) {
      if (mode_[i] == DriveMode::kTorque) {
        sim_.command_effort(i, 0.0);
      } else {
        sim_.command_position(i, sim_.true_position(i));
      }
    }
  }
  sim_.step(dt_ns);
}

}  // namespace sonoservo::fw
