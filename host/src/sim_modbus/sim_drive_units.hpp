// The drive side of the simulated Modbus drives: one register image per joint (the map of
// firmware/src/modbus/drive_register_map.hpp), the drive behaviour behind it (enable, fault
// reset on the rising edge, quick stop, home, modes) and the board's simulated plant it moves.
// No sockets, no clock: the server (modbus_sim_drives.cpp) feeds it requests and time steps.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "board/board.hpp"
#include "modbus/drive_register_map.hpp"
#include "sim/sim_joints.hpp"

namespace sonoservo::host {

using RegisterImage = std::array<std::uint16_t, fw::modbus::kRegisterCount>;

class SimDriveUnits {
 public:
  SimDriveUnits(const fw::Board& board, fw::WordOrder order);

  /// Joint index of a unit id, −1 when no joint has it.
  [[nodiscard]] int joint_of_unit(std::uint8_t unit) const { return unit_to_joint_[unit]; }
  [[nodiscard]] std::size_t n_joints() const { return n_; }

  /// Checks a write of `count` registers from `addr` with `values` (big-endian register
  /// values as sent) to joint `j`: 0 when accepted, else the Modbus exception code
  /// (2: outside registers 0..6, 3: a mode other than the joint's drive mode).
  [[nodiscard]] std::uint8_t check_write(std::size_t j, std::uint16_t addr, std::uint16_t count,
                                         const std::uint16_t* values) const;
  /// The joint's register image (what a read returns; writes land here).
  [[nodiscard]] RegisterImage& image(std::size_t j) { return image_[j]; }
  /// Takes in the command block after a write.
  void command_written(std::size_t j);

  /// Advances the drives and the plant by dt_ns and refreshes every status block.
  void step(std::int64_t dt_ns);

  /// Trips the drive (status fault, `code`, no torque) or clears the trip.
  void set_drive_fault(std::size_t j, std::uint16_t code);
  void clear_drive_fault(std::size_t j);
  [[nodiscard]] double true_position(std::size_t j) const { return plant_.true_position(j); }

 private:
  struct Drive {
    fw::modbus::DriveCommand cmd;
    std::uint16_t prev_control = 0;
    bool enabled = false;
    bool homed = false;
    std::uint16_t fault_code = 0;  ///< 0: no fault
    double setpoint = 0.0;         ///< velocity mode: integrated target [ju]
  };

  void refresh_status(std::size_t j);

  fw::Board board_;
  std::size_t n_;
  fw::WordOrder order_;
  fw::SimJoints plant_;
  std::array<Drive, fw::kMaxJoints> drive_{};
  std::array<RegisterImage, fw::kMaxJoints> image_{};
  std::array<int, 256> unit_to_joint_{};
};

}  // namespace sonoservo::host
