// Test-only CANopen rig: an in-memory CanTransport for the master, a tiny scripted CiA 402 slave
// (object dictionary, SDO server with segmented transfers, NMT, heartbeat, PDOs built from its
// own mapping objects, the power state machine, homing) and a world that connects them on a
// simulated clock. Minimal on purpose: the full simulated drive lives in host/src/sim_drives.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "board/board.hpp"
#include "can/can_transport.hpp"
#include "canopen/bus_clock.hpp"
#include "canopen/canopen_bus.hpp"
#include "canopen/cia402.hpp"

namespace sonoservo::canopen::test {

/// Fixed-capacity frame queue (allocation-free once built).
class FrameRing {
 public:
  bool push(const can::CanFrame& f);
  bool pop(can::CanFrame& f);
  [[nodiscard]] std::size_t size() const { return count_; }
  /// The i-th queued frame (0: the next to pop).
  [[nodiscard]] const can::CanFrame& at(std::size_t i) const {
    return ring_[(head_ + i) % ring_.size()];
  }

 private:
  std::array<can::CanFrame, 4096> ring_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
};

/// The master's side of an in-memory CAN bus.
class MemTransport final : public can::CanTransport {
 public:
  MemTransport();
  bool open(std::string& error) override;
  void close() override { bus_state = can::BusState::kClosed; }
  bool send(const can::CanFrame& frame) override;
  std::size_t receive(std::span<can::CanFrame> out) override;
  [[nodiscard]] can::BusState state() const override { return bus_state; }
  bool restart() override;
  [[nodiscard]] const can::TransportCounters& counters() const override { return counters_; }
  [[nodiscard]] const std::string& name() const override { return name_; }

  can::BusState bus_state = can::BusState::kActive;
  FrameRing to_bus;                     ///< sent by the master, not yet delivered
  FrameRing to_master;                  ///< sent by the drives (or injected), not yet received
  std::vector<can::CanFrame> sent_log;  ///< every frame the master sent (capacity reserved)
  int restarts = 0;
  bool restart_succeeds = false;

 private:
  can::TransportCounters counters_;
  std::string name_ = "mem:test";
};

/// One SDO write as the drive saw it.
struct SeenWrite {
  std::uint16_t index;
  std::uint8_t sub;
  std::uint32_t value;
  std::uint8_t size;
  friend bool operator==(const SeenWrite&, const SeenWrite&) = default;
};

enum class HomingScript : std::uint8_t { kSucceed, kError, kNever };

class ScriptedDrive {
 public:
  explicit ScriptedDrive(std::uint8_t node);

  /// Handles a frame on the bus at `now_ns`; responses go to `out`.
  void on_frame(const can::CanFrame& f, std::int64_t now_ns, FrameRing& out);
  /// Heartbeat production at `now_ns`.
  void tick(std::int64_t now_ns, FrameRing& out);

  // Object dictionary (index:sub → little-endian bytes).
  void set(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size);
  void set_bytes(std::uint16_t index, std::uint8_t sub, std::vector<std::uint8_t> bytes);
  [[nodiscard]] std::uint32_t get(std::uint16_t index, std::uint8_t sub) const;
  [[nodiscard]] bool has(std::uint16_t index, std::uint8_t sub) const;

  // Script.
  std::map<std::uint32_t, std::uint32_t> abort_on;  ///< (index << 8 | sub) → abort code
  bool answer_sdo = true;
  bool send_bootup = true;
  bool heartbeat = true;
  bool send_tpdos = true;
  bool wrong_toggle = false;  ///< segmented upload: repeat the first toggle
  HomingScript homing = HomingScript::kSucceed;
  int homing_cycles = 5;         ///< SYNCs until homing attained (or error)
  std::int32_t home_counts = 0;  ///< position after homing
  void fault();                  ///< enter fault (statusword 0x0008)

  std::vector<SeenWrite> writes;               ///< SDO downloads seen, in order
  std::vector<std::uint16_t> controlwords;     ///< every controlword received (RPDO)
  std::vector<std::uint32_t> aborts_received;  ///< SDO aborts sent by the client
  int syncs = 0;
  std::uint8_t node;
  std::uint8_t nmt = 0xFF;  ///< 0xFF: powered, not yet booted
  std::uint16_t statusword = 0x0040;

 private:
  void on_sdo(const can::CanFrame& f, FrameRing& out);
  void on_rpdo(const can::CanFrame& f);
  void on_sync(FrameRing& out);
  void step_state_machine(std::uint16_t cw);
  void send_tpdo(std::uint16_t comm, std::uint32_t base, FrameRing& out);
  void boot(std::int64_t now_ns, FrameRing& out);

  std::map<std::uint32_t, std::vector<std::uint8_t>> od_;
  std::int64_t next_heartbeat_ns_ = 0;
  // Segmented transfer state of the SDO server.
  std::uint32_t seg_key_ = 0;
  std::vector<std::uint8_t> seg_data_;
  std::size_t seg_offset_ = 0;
  bool seg_toggle_ = false;
  bool seg_download_ = false;
  DriveState state_ = DriveState::kSwitchOnDisabled;
  std::uint16_t last_sync_cw_ = 0;
  bool homing_running_ = false;
  int homing_count_ = 0;
};

/// The clock of the world: sleeping advances time and lets the drives run.
class World;
class SimClock final : public BusClock {
 public:
  explicit SimClock(World& w) : world_(&w) {}
  std::int64_t now_ns() override;
  void sleep_ns(std::int64_t ns) override;

 private:
  World* world_;
};

/// A board of `modes.size()` joints named x, y, z, … on nodes 1, 2, 3, …
fw::Board make_board(const std::vector<fw::DriveMode>& modes);

class World {
 public:
  explicit World(const fw::Board& board, const CanopenOptions& options = {});
  /// Delivers the master's frames to the drives and runs their heartbeats at now.
  void deliver();
  void advance(std::int64_t ns);
  /// One control cycle: begin_cycle, read, write, end_cycle, then 1 period of time.
  void cycle(std::span<const fw::JointCommand> cmds = {});
  /// init() the bus; fails the test on error.
  bool init(std::string& error) { return bus.init(error); }
  /// Cycles until enabled() or `max_cycles`; the number of cycles taken (−1: not enabled).
  int enable(int max_cycles = 50);

  fw::Board board;
  std::int64_t now = 1'000'000'000;
  MemTransport transport;
  std::vector<std::unique_ptr<ScriptedDrive>> drives;
  SimClock clock;
  CanopenBus bus;
  std::array<fw::JointFeedback, fw::kMaxJoints> feedback{};
  bool drives_online = true;  ///< false: nothing reaches the drives
};

}  // namespace sonoservo::canopen::test
