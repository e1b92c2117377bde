// ModbusBus over Modbus RTU on a pseudo-terminal: the bus opens the pty's slave side as its
// serial line; a single-unit libmodbus RTU server in the test answers on the master side
// (libmodbus's RTU server serves one unit id, so the board here has one joint).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <modbus/modbus.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <string>
#include <thread>

#include "modbus/drive_register_map.hpp"
#include "modbus_rig.hpp"

namespace sonoservo::fw::modbus_test {
namespace {

namespace mb = modbus;

/// One RTU drive (unit 1) on the master side of a pty: echoes the enable bit into the status.
struct RtuDrive {
  RtuDrive() {
    master = posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) return;
    slave_path = ptsname(master);
    ctx = modbus_new_rtu("/dev/null", 115200, 'N', 8, 1);  // the device is never opened
    modbus_set_socket(ctx, master);
    modbus_set_slave(ctx, 1);
    map = modbus_mapping_new(0, 0, mb::kRegisterCount, 0);
    mb::DriveStatus st;
    st.status = mb::status_bits::kReady;
    st.actual_position_counts = -123456;  // negative, both halves non-zero
    set_status(st);
    running = true;
    thread = std::thread([this] { serve(); });
  }
  ~RtuDrive() {
    running = false;
    if (thread.joinable()) thread.join();
    if (map != nullptr) modbus_mapping_free(map);
    if (ctx != nullptr) modbus_free(ctx);
    if (master >= 0) ::close(master);
  }
  void set_status(const mb::DriveStatus& st) {
    const auto r = mb::encode_status(st, WordOrder::kHighFirst);
    for (std::size_t k = 0; k < r.size(); ++k) map->tab_registers[mb::kStatusStart + k] = r[k];
  }
  void serve() {
    std::array<std::uint8_t, MODBUS_RTU_MAX_ADU_LENGTH> q{};
    while (running) {
      pollfd p{master, POLLIN, 0};
      if (poll(&p, 1, 10) <= 0) continue;
      const int len = modbus_receive(ctx, q.data());
      if (len <= 0) continue;
      modbus_reply(ctx, q.data(), len, map);
      // The drive follows the enable bit at once.
      const bool en = (map->tab_registers[mb::reg::kControl] & mb::control_bits::kEnable) != 0;
      auto& s = map->tab_registers[mb::kStatusStart];
      s = static_cast<std::uint16_t>(en ? (s | mb::status_bits::kEnabled)
                                        : (s & ~mb::status_bits::kEnabled));
      served.fetch_add(1);  // after every access to the map: the test reads it after this
    }
  }

  int master = -1;
  std::string slave_path;
  modbus_t* ctx = nullptr;
  modbus_mapping_t* map = nullptr;
  std::atomic<bool> running{false};
  std::atomic<int> served{0};
  std::thread thread;
};

TEST(ModbusBusRtu, InitReadsAndEnablesOverAPty) {
  RtuDrive drive;
  ASSERT_FALSE(drive.slave_path.empty());
  Board b = modbus_board(RigOptions{});
  b.n_joints = 1;
  b.modbus.transport = ModbusTransport::kRtu;
  b.modbus.device.assign(drive.slave_path);
  b.modbus.timeout_ns = 50'000'000;
  ModbusBus bus(b);
  std::string err;
  ASSERT_TRUE(bus.init(err)) << err;
  std::array<JointFeedback, 1> fb{};
  bool on = false;
  bus.enable();
  for (int k = 0; k < 2000 && !on; ++k) {
    const std::int64_t now = mono_ns();
    bus.begin_cycle(now);
    bus.read(fb);
    bus.end_cycle(now);
    on = bus.enabled();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_TRUE(on) << bus.fault_message();
  EXPECT_EQ(bus.drive_status(0).actual_position_counts, -123456);
  EXPECT_NEAR(fb[0].position, mb::counts_to_ju(b.joints[0], -123456), 1e-9);
  EXPECT_EQ(bus.fault_bits(), 0U) << bus.fault_message();
  bus.stop();  // no more requests: the map is quiet
  EXPECT_GT(drive.served.load(), 2);
  // The drive's enable bit came over the line.
  EXPECT_TRUE(drive.map->tab_registers[mb::reg::kControl] & mb::control_bits::kEnable);
}

TEST(ModbusBusRtu, MissingTtyIsAClearInitError) {
  Board b = modbus_board(RigOptions{});
  b.modbus.transport = ModbusTransport::kRtu;
  b.modbus.device.assign("/dev/sonoservo-no-such-tty");
  ModbusBus bus(b);
  std::string err;
  EXPECT_FALSE(bus.init(err));
  EXPECT_NE(err.find("modbus /dev/sonoservo-no-such-tty: connect failed"), std::string::npos)
      << err;
}

}  // namespace
}  // namespace sonoservo::fw::modbus_test
