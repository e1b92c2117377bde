// Injected drive and bus faults across process boundaries: `sonoservo-ctl` drives
// `sonoservo sim drives` (CANopen CiA 402 over an SLCAN pty, or Modbus TCP on loopback); this
// test is the host (an authenticated session) and injects each fault through the simulator's
// control socket. Every fault must produce its documented reaction (docs/safety.md: a bus
// fault disables the drives, mode fault) and the robot must come back after a fault reset.
//
// Latency: the controller stamps its FAULT event with CLOCK_MONOTONIC, the clock this test
// reads just before it injects, so fault time − injection time is the reaction latency. It is
// printed; the bound asserted is the watchdog's timeout + one cycle + 60 ms of slack for a
// loaded, non-real-time test machine. The exact "timeout + one cycle" is asserted on a
// simulated clock in tests/firmware/canopen and tests/firmware/modbus.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli/session_client.hpp"
#include "cli/spawn.hpp"
#include "link/host_link.hpp"
#include "sonoservo/protocol/describe.hpp"
#include "sonoservo/protocol/mac.hpp"
#include "sonoservo/protocol_io/keyfile.hpp"

namespace sonoservo::host {
namespace {

namespace fs = std::filesystem;
using protocol::CommandCode;
using protocol::FaultCode;
using protocol::Mode;
constexpr std::int64_t kMs = 1'000'000;

bool wait_file(const std::string& path, ChildProcess& child, int timeout_ms) {
  for (int i = 0; i < timeout_ms / 10; ++i) {
    std::ifstream f(path);
    std::string s;
    if (f >> s && !s.empty()) return true;
    if (!child.running()) return false;
    ::usleep(10'000);
  }
  return false;
}

std::string first_word(const std::string& path) {
  std::ifstream f(path);
  std::string s;
  f >> s;
  return s;
}

/// One line to the simulator's control socket; its one-line reply.
std::string control(const std::string& socket_path, const std::string& line) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return "error: socket";
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", socket_path.c_str());
  std::string reply;
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-reinterpret-cast): the sockets API
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0) {
    const std::string msg = line + "\n";
    if (::write(fd, msg.data(), msg.size()) == static_cast<ssize_t>(msg.size())) {
      timeval tv{2, 0};
      ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
      char c = 0;
      for (int i = 0; i < 4096 && ::read(fd, &c, 1) == 1 && c != '\n'; ++i) reply.push_back(c);
    }
  } else {
    reply = "error: connect";
  }
  ::close(fd);
  return reply;
}

struct Fault {
  const char* inject;       ///< control-socket command
  FaultCode expected;       ///< the fault the controller must raise
  std::int64_t timeout_ns;  ///< its watchdog's timeout (0: immediate)
  /// Another fault that may come first and is as right (a drive fault comes with its EMCY; a
  /// slow Modbus round may trip the feedback watchdog before the request timeout is reported).
  FaultCode or_else = expected;
};

class BusFaults : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    ASSERT_TRUE(protocol::crypto_init());
    char tmpl[] = "/tmp/sonoservo-busfaults-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    const std::string board = std::string(SONOSERVO_BOARDS_DIR) + "/sim3.yaml";
    const bool canopen = GetParam() == "canopen";
    std::vector<std::string> sim = {
        SONOSERVO_HOST_BIN, "sim",       "drives",           "--board", board,    "--ready-file",
        dir_ + "/ready",    "--control", dir_ + "/ctl.sock", "--quiet", "--seed", "7"};
    if (canopen) {
      sim.insert(sim.end(), {"--protocol", "canopen", "--slcan-link", dir_ + "/tty"});
    } else {
      sim.insert(sim.end(), {"--protocol", "modbus", "--modbus-listen", "127.0.0.1:0"});
    }
    std::string error;
    ASSERT_TRUE(sim_.start(sim, error)) << error;
    ASSERT_TRUE(wait_file(dir_ + "/ready", sim_, 10'000)) << "sim drives not ready";

    key_.fill(0);
    protocol::random_bytes(key_);
    ASSERT_TRUE(protocol_io::write_key_file(dir_ + "/link.key", key_, false, error)) << error;
    std::vector<std::string> ctl = {SONOSERVO_CTL_BIN, "--key",           dir_ + "/link.key",
                                    "--listen",        "127.0.0.1:0",     "--port-file",
                                    dir_ + "/port",    "--board",         board,
                                    "--quiet",         "--overrun-limit", "200",
                                    "--log",           dir_ + "/ctl.log"};
    if (canopen) {
      ctl.insert(ctl.end(), {"--bus", "canopen", "--can", "slcan:" + dir_ + "/tty"});
    } else {
      ctl.insert(ctl.end(),
                 {"--bus", "modbus", "--modbus", "127.0.0.1:" + first_word(dir_ + "/ready")});
    }
    ASSERT_TRUE(ctl_.start(ctl, error)) << error;
    ASSERT_TRUE(wait_file(dir_ + "/port", ctl_, 10'000)) << "controller did not start";
    protocol_io::Address addr;
    const int port = std::atoi(first_word(dir_ + "/port").c_str());
    ASSERT_TRUE(protocol_io::resolve("127.0.0.1", static_cast<std::uint16_t>(port), addr, error));
    link_ = std::make_unique<HostLink>(key_, protocol::EndpointConfig{});
    ASSERT_TRUE(link_->open(addr, error)) << error;
    s_ = std::make_unique<SessionClient>(*link_, true);
    ASSERT_TRUE(s_->wait_for([this] { return link_->endpoint().established(); }, 3.0));
  }
  void TearDown() override {
    if (ctl_.running()) {
      EXPECT_EQ(ctl_.stop(3000), 0) << "controller exit status";
      // The controller left the drives off: CANopen drives disabled and pre-operational.
      const std::string status = control(dir_ + "/ctl.sock", "status");
      if (GetParam() == "canopen") {
        EXPECT_EQ(status.rfind("ok", 0), 0U) << status;
        EXPECT_EQ(status.find(":enabled"), std::string::npos) << status;
        EXPECT_EQ(status.find(":operational"), std::string::npos) << status;
        EXPECT_NE(status.find(":pre-operational"), std::string::npos) << status;
      }
    }
    sim_.stop(3000);
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  void bring_up() {
    ASSERT_EQ(s_->command(CommandCode::kStartup), protocol::Reason::kNone);
    ASSERT_TRUE(s_->wait_for([this] { return s_->state.mode == Mode::kIdle; }, 3.0))
        << "drives not enabled, mode " << static_cast<int>(s_->state.mode);
  }

  /// Injects `f`, waits for the controller's FAULT event and the disabled state; returns the
  /// latency [ns] (−1: not seen).
  std::int64_t inject(const Fault& f) {
    s_->faults.clear();
    const std::int64_t t0 = session_now_ns();
    const std::string reply = control(dir_ + "/ctl.sock", f.inject);
    EXPECT_EQ(reply.rfind("ok", 0), 0U) << f.inject << ": " << reply;
    std::int64_t latency = -1;
    s_->wait_for(
        [&] {
          for (const auto& e : s_->faults) {
            if (e.raised && (e.code == f.expected || e.code == f.or_else)) {
              latency = e.time_ns - t0;
              return true;
            }
          }
          return false;
        },
        3.0);
    EXPECT_GE(latency, 0) << f.inject << ": no " << protocol::to_string(f.expected) << " event";
    EXPECT_TRUE(s_->wait_for([this] { return s_->state.mode == Mode::kFault; }, 2.0))
        << f.inject << ": reaction is disable (mode fault), got mode "
        << static_cast<int>(s_->state.mode);
    std::printf("[ latency  ] %s: %s after %.1f ms (timeout %.0f ms)\n", f.inject,
                protocol::to_string(f.expected), static_cast<double>(latency) / 1e6,
                static_cast<double>(f.timeout_ns) / 1e6);
    EXPECT_LE(latency, f.timeout_ns + 1 * kMs + 60 * kMs) << f.inject;
    return latency;
  }

  void recover() {
    EXPECT_EQ(control(dir_ + "/ctl.sock", "clear").rfind("ok", 0), 0U);
    // A drive may need a moment to answer again (Modbus reconnect, heartbeats resuming).
    bool reset = false;
    for (int i = 0; i < 30 && !reset; ++i) {  // up to about 3 s
      reset = s_->command(CommandCode::kFaultReset) == protocol::Reason::kNone &&
              s_->wait_for([this] { return s_->state.mode == Mode::kOff; }, 0.5);
      if (!reset) s_->wait_for([] { return false; }, 0.1);  // refused: the fault is still active
    }
    ASSERT_TRUE(reset) << "no fault reset, mode " << static_cast<int>(s_->state.mode)
                       << ", faults 0x" << std::hex << s_->state.active_faults;
    bring_up();
    EXPECT_EQ(s_->state.active_faults, 0U);
  }

  std::string dir_;
  protocol::Key key_{};
  ChildProcess sim_;
  ChildProcess ctl_;
  std::unique_ptr<HostLink> link_;
  std::unique_ptr<SessionClient> s_;
};

TEST_P(BusFaults, EachInjectedFaultDisablesAndTheRobotComesBack) {
  const bool canopen = GetParam() == "canopen";
  const std::int64_t heartbeat = 20 * kMs;  // sim3's drive_heartbeat_ms
  const std::int64_t modbus_timeout = 10 * kMs;
  std::vector<Fault> faults;
  if (canopen) {
    faults = {{"heartbeat-stop 2", FaultCode::kDriveHeartbeat, heartbeat},
              {"silent 3", FaultCode::kDriveHeartbeat, heartbeat},
              {"emcy 1 0x2310", FaultCode::kDriveEmergency, 0},
              {"drive-fault 2", FaultCode::kDriveFault, 0, FaultCode::kDriveEmergency},
              {"delay 40", FaultCode::kDriveHeartbeat, heartbeat}};
  } else {
    faults = {{"silent 2", FaultCode::kBusError, modbus_timeout},
              {"exception 3 4", FaultCode::kBusError, 0},
              {"drive-fault 1", FaultCode::kDriveFault, 0},
              {"delay 40", FaultCode::kBusError, modbus_timeout, FaultCode::kDriveHeartbeat},
              {"disconnect", FaultCode::kBusError, 0}};
  }
  bring_up();
  for (const Fault& f : faults) {
    SCOPED_TRACE(f.inject);
    inject(f);
    recover();
  }
}

TEST_P(BusFaults, LineNoiseIsSurvivedAndNothingMovesUnexpectedly) {
  if (GetParam() != "canopen") GTEST_SKIP() << "line noise is an SLCAN (serial) fault";
  bring_up();
  const auto before = s_->state.tip_position_mm;
  // Truncated lines are dropped by the controller's SLCAN decoder (counted); a lost TPDO for a
  // cycle is not a fault, so the drives stay enabled, or — if enough are lost in a row to trip
  // the heartbeat watchdog — are disabled. Either way nothing moves and the controller lives.
  EXPECT_EQ(control(dir_ + "/ctl.sock", "truncate 0.05").rfind("ok", 0), 0U);
  s_->wait_for([] { return false; }, 1.0);
  EXPECT_EQ(control(dir_ + "/ctl.sock", "clear").rfind("ok", 0), 0U);
  s_->wait_for([] { return false; }, 0.2);
  EXPECT_TRUE(ctl_.running());
  EXPECT_TRUE(s_->state.mode == Mode::kIdle || s_->state.mode == Mode::kFault)
      << static_cast<int>(s_->state.mode);
  double moved = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double d = s_->state.tip_position_mm[static_cast<std::size_t>(i)] -
                     before[static_cast<std::size_t>(i)];
    moved += d * d;
  }
  EXPECT_LT(moved, 0.1 * 0.1);
  const std::uint64_t states = s_->states;
  EXPECT_TRUE(s_->wait_for([&] { return s_->states > states + 5; }, 1.0)) << "no STATE";
}

INSTANTIATE_TEST_SUITE_P(Buses, BusFaults, ::testing::Values("canopen", "modbus"),
                         [](const auto& p) { return p.param; });

}  // namespace
}  // namespace sonoservo::host
