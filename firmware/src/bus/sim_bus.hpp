// JointBus over the in-process simulated joints (sim/sim_joints.hpp). Enabling takes a
// configurable number of cycles, as real drives take time through their state machine.
#pragma once

#include "board/board.hpp"
#include "bus/joint_bus.hpp"
#include "sim/sim_joints.hpp"

namespace sonoservo::fw {

class SimBus final : public JointBus {
 public:
  /// Builds the simulation of `board` (requires board.has_sim), joints at rest at `q0`.
  SimBus(const Board& board, const JointVector& q0, int enable_cycles = 20);
  bool init(std::string& error) override;
  void enable() override;
  void disable() override;
  [[nodiscard]] bool enabled() const override { return enabled_; }
  void read(std::span<JointFeedback> out) override;
  void write(std::span<const JointCommand> cmds) override;
  [[nodiscard]] std::uint32_t fault_bits() const override;
  [[nodiscard]] std::uint8_t fault_joint() const override;
  void advance(std::int64_t dt_ns) override;

  /// The plant, for fault injection and ground truth in tests.
  [[nodiscard]] SimJoints& plant() { return sim_; }
  [[nodiscard]] const SimJoints& plant() const { return sim_; }

 private:
  std::size_t n_;
  std::array<DriveMode, kMaxJoints> mode_{};
  SimJoints sim_;
  int enable_cycles_;
  int enabling_left_ = -1;  ///< −1: not enabling
  bool enabled_ = false;
};

}  // namespace sonoservo::fw
