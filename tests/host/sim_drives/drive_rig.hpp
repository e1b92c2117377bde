// Test rig for the simulated drives: the sim3 board's network on a simulated clock, with a
// minimal CANopen master's helpers (NMT, SYNC, expedited SDO).
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "board/board_loader.hpp"
#include "sim_drives/drive_network.hpp"

namespace sonoservo::host::sim_drives::test {

inline fw::Board load_sim3(bool torque = false) {
  fw::Board b;
  std::string err;
  EXPECT_TRUE(fw::load_board(std::string(SONOSERVO_BOARDS_DIR) + "/sim3.yaml", b, err)) << err;
  if (torque) {
    for (std::size_t i = 0; i < b.n_joints; ++i) b.joints[i].drive_mode = fw::DriveMode::kTorque;
  }
  return b;
}

inline can::CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  can::CanFrame f;
  f.id = id;
  for (const std::uint8_t b : bytes) f.data[f.len++] = b;
  return f;
}

struct Rig {
  fw::Board board;
  std::unique_ptr<DriveNetwork> net;
  std::int64_t now = 0;

  explicit Rig(bool torque = false) : board(load_sim3(torque)) {
    net = std::make_unique<DriveNetwork>(board);
    net->power_on(now);
  }

  std::vector<can::CanFrame> take() {
    const auto f = net->output().frames();
    std::vector<can::CanFrame> v(f.begin(), f.end());
    net->output().clear();
    return v;
  }
  std::vector<can::CanFrame> send(const can::CanFrame& f) {
    net->receive(f, now);
    return take();
  }
  /// Advances the simulated clock by `ms` milliseconds in 1 ms steps; returns the frames sent.
  std::vector<can::CanFrame> run_ms(int ms) {
    std::vector<can::CanFrame> all;
    for (int i = 0; i < ms; ++i) {
      now += 1'000'000;
      net->advance(now);
      for (const auto& f : take()) all.push_back(f);
    }
    return all;
  }
  std::vector<can::CanFrame> nmt(canopen::NmtCommand cs, std::uint8_t node) {
    return send(frame(0, {static_cast<std::uint8_t>(cs), node}));
  }
  std::vector<can::CanFrame> sync() { return send(frame(canopen::kSyncId, {})); }

  /// One SDO request; the response's data, or nullopt when the drive did not answer.
  std::optional<std::array<std::uint8_t, 8>> sdo(std::uint8_t node,
                                                 std::array<std::uint8_t, 8> req) {
    can::CanFrame f;
    f.id = canopen::kSdoRxBase + node;
    f.len = 8;
    f.data = req;
    for (const auto& r : send(f)) {
      if (r.id == canopen::kSdoTxBase + node) return r.data;
    }
    return std::nullopt;
  }
  /// Expedited download; 0 or the abort code (0xFFFFFFFF: no answer).
  std::uint32_t write(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                      std::uint8_t size) {
    std::array<std::uint8_t, 8> req{};
    req[0] = static_cast<std::uint8_t>(0x23 | ((4 - size) << 2));
    req[1] = static_cast<std::uint8_t>(index);
    req[2] = static_cast<std::uint8_t>(index >> 8);
    req[3] = sub;
    for (int i = 0; i < 4; ++i) req[4 + i] = static_cast<std::uint8_t>(value >> (8 * i));
    const auto r = sdo(node, req);
    if (!r) return 0xFFFF'FFFFU;
    if ((*r)[0] == 0x80) return abort_of(*r);
    EXPECT_EQ((*r)[0], 0x60);
    return 0;
  }
  /// Expedited upload; 0 or the abort code.
  std::uint32_t read(std::uint8_t node, std::uint16_t index, std::uint8_t sub,
                     std::uint32_t& value) {
    std::array<std::uint8_t, 8> req{
        0x40, static_cast<std::uint8_t>(index), static_cast<std::uint8_t>(index >> 8), sub, 0, 0, 0,
        0};
    const auto r = sdo(node, req);
    if (!r) return 0xFFFF'FFFFU;
    if ((*r)[0] == 0x80) return abort_of(*r);
    value = static_cast<std::uint32_t>((*r)[4] | ((*r)[5] << 8) | ((*r)[6] << 16)) |
            (static_cast<std::uint32_t>((*r)[7]) << 24);
    return 0;
  }
  static std::uint32_t abort_of(const std::array<std::uint8_t, 8>& r) {
    return static_cast<std::uint32_t>(r[4] | (r[5] << 8) | (r[6] << 16)) |
           (static_cast<std::uint32_t>(r[7]) << 24);
  }
};

inline int count_id(const std::vector<can::CanFrame>& v, std::uint32_t id) {
  int n = 0;
  for (const auto& f : v) n += f.id == id ? 1 : 0;
  return n;
}

inline const can::CanFrame* find_id(const std::vector<can::CanFrame>& v, std::uint32_t id) {
  for (const auto& f : v) {
    if (f.id == id) return &f;
  }
  return nullptr;
}

}  // namespace sonoservo::host::sim_drives::test
