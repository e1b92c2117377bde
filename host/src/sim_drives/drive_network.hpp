// N simulated CiA 402 drives on one simulated CAN bus, moving the joints of one SimJoints plant
// built from a board. Frames in, frames out; the plant is stepped at a fixed step by the time
// passed in. Pure logic: no OS headers.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "board/board.hpp"
#include "sim/sim_joints.hpp"
#include "sim_drives/cia402_drive.hpp"

namespace sonoservo::host::sim_drives {

struct NetworkCounters {
  std::uint64_t frames_in = 0;   ///< frames put on the bus by the master
  std::uint64_t frames_out = 0;  ///< frames the drives sent
  std::uint64_t plant_steps = 0;
};

class DriveNetwork {
 public:
  /// One drive per board joint (node id = joint bus_node_id). `board.has_sim` must hold; the
  /// plant starts at rest at the board's home pose.
  explicit DriveNetwork(const fw::Board& board, std::int64_t step_ns = 1'000'000);

  /// Powers every drive on at `now_ns` (boot-up messages into output()).
  void power_on(std::int64_t now_ns);
  /// A frame from the master: the plant is first advanced to `now_ns`.
  void receive(const can::CanFrame& f, std::int64_t now_ns);
  /// Steps drives and plant up to `now_ns` in steps of step_ns (catches up at most 1 s; a
  /// longer gap is skipped).
  void advance(std::int64_t now_ns);
  /// When the next plant step is due [ns].
  [[nodiscard]] std::int64_t next_step_ns() const { return last_ns_ + step_ns_; }

  /// Frames the drives sent since the last clear (in order).
  [[nodiscard]] FrameList& output() { return out_; }

  [[nodiscard]] std::size_t size() const { return n_; }
  [[nodiscard]] Cia402Drive& drive(std::size_t i) { return drives_[i]; }
  [[nodiscard]] const Cia402Drive& drive(std::size_t i) const { return drives_[i]; }
  /// The drive with node id `node`, or nullptr.
  [[nodiscard]] Cia402Drive* by_node(std::uint8_t node);
  [[nodiscard]] fw::SimJoints& plant() { return plant_; }
  [[nodiscard]] const fw::SimJoints& plant() const { return plant_; }
  [[nodiscard]] const NetworkCounters& counters() const { return counters_; }
  /// SDO transfers completed by all drives (downloads + uploads).
  [[nodiscard]] std::uint64_t sdo_transfers() const;

 private:
  void collect(std::size_t before);

  fw::SimJoints plant_;
  std::array<Cia402Drive, fw::kMaxJoints> drives_{};
  std::size_t n_ = 0;
  std::int64_t step_ns_;
  std::int64_t last_ns_ = 0;
  FrameList out_;
  NetworkCounters counters_;
};

}  // namespace sonoservo::host::sim_drives
