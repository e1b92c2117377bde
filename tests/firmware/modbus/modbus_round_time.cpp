// Measures the Modbus TCP round time on loopback for the 3 joints of sim3 (one write of the
// command block and one read of the status block per joint) through ModbusBus and the
// simulated drives, and prints median and max. Usage: modbus_round_time [seconds×1000 cycles]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "board/board_loader.hpp"
#include "modbus/io/modbus_bus.hpp"
#include "sim_modbus/modbus_sim_drives.hpp"

using namespace sonoservo;

int main(int argc, char** argv) {
  const int cycles = argc > 1 ? std::atoi(argv[1]) : 1000;
  fw::Board board;
  std::string err;
  if (!fw::load_board(std::string(SONOSERVO_BOARDS_DIR) + "/sim3.yaml", board, err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  board.bus = fw::BusType::kModbus;
  board.watchdogs.drive_heartbeat_ns = 50'000'000;
  host::ModbusSimConfig cfg;
  cfg.listen = "127.0.0.1:0";
  host::ModbusSimDrives sim(board, cfg);
  if (!sim.start(err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  board.modbus.device.assign("127.0.0.1:" + std::to_string(sim.port()));
  fw::ModbusBus bus(board);
  if (!bus.init(err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  std::array<fw::JointFeedback, 3> fb{};
  std::vector<std::int64_t> ages;
  ages.reserve(static_cast<std::size_t>(cycles) * 3);
  for (int k = 0; k < cycles; ++k) {
    const auto now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::steady_clock::now().time_since_epoch())
                         .count();
    bus.begin_cycle(now);
    bus.read(fb);
    bus.end_cycle(now);
    for (std::size_t i = 0; i < 3; ++i) ages.push_back(bus.feedback_age_ns(i));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const auto c = bus.counters();
  std::sort(ages.begin(), ages.end());
  const auto pct = [&](double p) {
    return ages.empty()
               ? 0.0
               : static_cast<double>(
                     ages[static_cast<std::size_t>(p * static_cast<double>(ages.size() - 1))]) *
                     1e-6;
  };
  std::printf(
      "modbus tcp loopback, 3 joints (6 transactions per round): %llu rounds, "
      "round p50 %.1f us, max %.1f us; feedback age at begin_cycle p50 %.2f ms, p99 %.2f ms, "
      "max %.2f ms (measured in whole cycles); timeouts %llu\n",
      static_cast<unsigned long long>(c.rounds), static_cast<double>(c.round_p50_ns) * 1e-3,
      static_cast<double>(c.round_max_ns) * 1e-3, pct(0.5), pct(0.99), pct(1.0),
      static_cast<unsigned long long>(c.timeouts));
  bus.stop();
  sim.stop();
  return c.rounds > 0 && c.timeouts == 0 ? 0 : 1;
}
