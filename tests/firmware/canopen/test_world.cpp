// The in-memory bus and the simulated world of the CANopen tests (scripted_drive.hpp).
#include <memory>

#include "scripted_drive.hpp"

namespace sonoservo::canopen::test {

bool FrameRing::push(const can::CanFrame& f) {
  if (count_ == ring_.size()) return false;
  ring_[(head_ + count_) % ring_.size()] = f;
  ++count_;
  return true;
}

bool FrameRing::pop(can::CanFrame& f) {
  if (count_ == 0) return false;
  f = ring_[head_];
  head_ = (head_ + 1) % ring_.size();
  --count_;
  return true;
}

MemTransport::MemTransport() {
  sent_log.reserve(1U << 18);
}

bool MemTransport::open(std::string& /*error*/) {
  bus_state = can::BusState::kActive;
  return true;
}

bool MemTransport::send(const can::CanFrame& frame) {
  if (bus_state == can::BusState::kBusOff || bus_state == can::BusState::kClosed) return false;
  if (sent_log.size() < sent_log.capacity()) sent_log.push_back(frame);
  ++counters_.tx_frames;
  return to_bus.push(frame);
}

std::size_t MemTransport::receive(std::span<can::CanFrame> out) {
  std::size_t n = 0;
  while (n < out.size() && to_master.pop(out[n])) ++n;
  counters_.rx_frames += n;
  return n;
}

bool MemTransport::restart() {
  ++restarts;
  if (restart_succeeds) bus_state = can::BusState::kActive;
  return restart_succeeds;
}

std::int64_t SimClock::now_ns() {
  return world_->now;
}
void SimClock::sleep_ns(std::int64_t ns) {
  world_->advance(ns);
}

fw::Board make_board(const std::vector<fw::DriveMode>& modes) {
  fw::Board b;
  b.bus = fw::BusType::kCanopen;
  b.n_joints = modes.size();
  const char* names[] = {"x", "y", "z", "a", "b", "c", "d", "e"};
  for (std::size_t i = 0; i < modes.size(); ++i) {
    fw::JointConfig& j = b.joints[i];
    j.name.assign(names[i]);
    j.drive_mode = modes[i];
    j.bus_node_id = static_cast<std::uint8_t>(i + 1);
    j.gear_ratio = 10.0;
    j.encoder_counts_per_rev = 4096;
    j.gains.kp = 20.0;
  }
  b.watchdogs.drive_heartbeat_ns = 20'000'000;
  b.canopen.heartbeat_producer_ns = 5'000'000;
  return b;
}

World::World(const fw::Board& b, const CanopenOptions& options)
    : board(b), clock(*this), bus(board, transport, clock, options) {
  for (std::size_t i = 0; i < board.n_joints; ++i) {
    drives.push_back(std::make_unique<ScriptedDrive>(board.joints[i].bus_node_id));
  }
}

void World::deliver() {
  can::CanFrame f;
  while (transport.to_bus.pop(f)) {
    if (!drives_online) continue;
    for (auto& d : drives) d->on_frame(f, now, transport.to_master);
  }
  if (!drives_online) return;
  for (auto& d : drives) d->tick(now, transport.to_master);
}

void World::advance(std::int64_t ns) {
  now += ns;
  deliver();
}

void World::cycle(std::span<const fw::JointCommand> cmds) {
  bus.begin_cycle(now);
  bus.read(std::span<fw::JointFeedback>(feedback.data(), board.n_joints));
  bus.write(cmds);
  bus.end_cycle(now);
  advance(board.period_ns);
}

int World::enable(int max_cycles) {
  bus.enable();
  for (int k = 0; k < max_cycles; ++k) {
    if (bus.enabled()) return k;
    cycle();
  }
  return bus.enabled() ? max_cycles : -1;
}

}  // namespace sonoservo::canopen::test
