#include "sim_drives/drive_network.hpp"

namespace sonoservo::host::sim_drives {

DriveNetwork::DriveNetwork(const fw::Board& board, std::int64_t step_ns)
    : plant_(fw::sim_config_from_board(board)), step_ns_(step_ns > 0 ? step_ns : 1'000'000) {
  n_ = plant_.n_joints();
  plant_.reset(board.home);
  for (std::size_t i = 0; i < n_; ++i) drives_[i] = Cia402Drive(drive_config_from_board(board, i));
}

void DriveNetwork::collect(std::size_t before) {
  counters_.frames_out += out_.size() - before;
}

void DriveNetwork::power_on(std::int64_t now_ns) {
  last_ns_ = now_ns;
  const std::size_t before = out_.size();
  for (std::size_t i = 0; i < n_; ++i) drives_[i].power_on(now_ns, plant_, out_);
  collect(before);
}

void DriveNetwork::receive(const can::CanFrame& f, std::int64_t now_ns) {
  advance(now_ns);
  ++counters_.frames_in;
  const std::size_t before = out_.size();
  for (std::size_t i = 0; i < n_; ++i) drives_[i].receive(f, now_ns, plant_, out_);
  collect(before);
}

void DriveNetwork::advance(std::int64_t now_ns) {
  if (now_ns - last_ns_ > 1'000'000'000) last_ns_ = now_ns - step_ns_;  // process was stopped
  const std::size_t before = out_.size();
  while (now_ns - last_ns_ >= step_ns_) {
    for (std::size_t i = 0; i < n_; ++i) drives_[i].step(last_ns_, step_ns_, plant_, out_);
    plant_.step(step_ns_);
    last_ns_ += step_ns_;
    ++counters_.plant_steps;
  }
  collect(before);
}

Cia402Drive* DriveNetwork::by_node(std::uint8_t node) {
  for (std::size_t i = 0; i < n_; ++i) {
    if (drives_[i].config().node_id == node) return &drives_[i];
  }
  return nullptr;
}

std::uint64_t DriveNetwork::sdo_transfers() const {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    n += drives_[i].sdo_counters().downloads + drives_[i].sdo_counters().uploads;
  }
  return n;
}

}  // namespace sonoservo::host::sim_drives
