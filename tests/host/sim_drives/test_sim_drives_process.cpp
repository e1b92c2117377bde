// The real `sonoservo sim drives` process: open its pty through the symlink as a controller
// would open a CANable, speak SLCAN with the project's codec (open, NMT reset → boot-ups, SDO
// read of 1000h, NMT start, SYNC → TPDOs), stop a heartbeat over the control socket, and check
// that bad command lines exit 2. Every wait is bounded in time.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "can/slcan_codec.hpp"
#include "cli/spawn.hpp"

namespace sonoservo::host {
namespace {

namespace slcan = can::slcan;

std::int64_t mono_ms() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000 + ts.tv_nsec / 1'000'000;
}

class SimDrivesProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/sonoservo-simdrv-XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    ASSERT_NE(d, nullptr);
    dir_ = d;
    link_ = dir_ + "/tty";
    ready_ = dir_ + "/ready";
    control_ = dir_ + "/control";
    std::string err;
    ASSERT_TRUE(
        child_.start({SONOSERVO_HOST_BIN, "sim", "drives", "--slcan-link", link_, "--ready-file",
                      ready_, "--control", control_, "--seed", "7", "--quiet"},
                     err))
        << err;
    std::string slave;
    for (int i = 0; i < 500 && slave.empty(); ++i) {  // up to 5 s
      std::ifstream f(ready_);
      std::getline(f, slave);
      if (slave.empty()) {
        ASSERT_TRUE(child_.running()) << "sonoservo sim drives exited";
        ::usleep(10'000);
      }
    }
    ASSERT_FALSE(slave.empty()) << "no ready file";
    EXPECT_EQ(std::filesystem::read_symlink(link_).string(), slave);
    fd_ = ::open(link_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    ASSERT_GE(fd_, 0) << std::strerror(errno);
    termios t{};
    ASSERT_EQ(::tcgetattr(fd_, &t), 0);
    ::cfmakeraw(&t);
    ASSERT_EQ(::tcsetattr(fd_, TCSANOW, &t), 0);
  }
  void TearDown() override {
    if (fd_ >= 0) ::close(fd_);
    EXPECT_EQ(child_.stop(3000), 0);
    EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(link_)))
        << "the symlink was not removed";
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  void say(const std::string& text) {
    ASSERT_EQ(::write(fd_, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  }
  void send(const can::CanFrame& f) {
    std::array<char, slcan::kMaxLine> buf{};
    const std::size_t n = slcan::encode_frame(f, buf);
    ASSERT_GT(n, 0U);
    say(std::string(buf.data(), n));
  }
  /// Reads lines for up to `ms`, stopping early when `done` holds after a line.
  void read_lines(int ms, const std::function<bool(const slcan::Line&)>& done) {
    const std::int64_t end = mono_ms() + ms;
    slcan::Line line;
    std::array<std::uint8_t, 512> buf{};
    while (mono_ms() < end) {
      pollfd p{fd_, POLLIN, 0};
      (void)::poll(&p, 1, 5);
      const ssize_t n = ::read(fd_, buf.data(), buf.size());
      for (ssize_t i = 0; i < n; ++i) {
        if (dec_.push(buf[static_cast<std::size_t>(i)], line) && done(line)) return;
      }
    }
  }
  std::vector<can::CanFrame> frames_for(int ms) {
    std::vector<can::CanFrame> v;
    read_lines(ms, [&](const slcan::Line& l) {
      if (l.kind == slcan::LineKind::kFrame) v.push_back(l.frame);
      return false;
    });
    return v;
  }
  std::string control(const std::string& cmd) {
    const int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, control_.c_str(), sizeof(addr.sun_path) - 1);
    if (::connect(s, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
      ::close(s);
      return "connect failed";
    }
    const std::string line = cmd + "\n";
    (void)::send(s, line.data(), line.size(), 0);
    std::string reply;
    const std::int64_t end = mono_ms() + 2000;
    char c = 0;
    while (mono_ms() < end && reply.find('\n') == std::string::npos) {
      pollfd p{s, POLLIN, 0};
      if (::poll(&p, 1, 50) > 0 && ::recv(s, &c, 1, 0) == 1) reply += c;
    }
    ::close(s);
    if (!reply.empty() && reply.back() == '\n') reply.pop_back();
    return reply;
  }
  void open_channel() {
    say("C\rS8\rO\r");
    int acks = 0;
    read_lines(2000, [&](const slcan::Line& l) {
      acks += l.kind == slcan::LineKind::kOk ? 1 : 0;
      return acks == 3;
    });
    ASSERT_EQ(acks, 3);
  }

  ChildProcess child_;
  std::string dir_, link_, ready_, control_;
  int fd_ = -1;
  slcan::Decoder dec_;
};

can::CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  can::CanFrame f;
  f.id = id;
  for (const std::uint8_t b : bytes) f.data[f.len++] = b;
  return f;
}

TEST_F(SimDrivesProcess, BootSdoStartAndSync) {
  open_channel();
  send(frame(0x000, {0x82, 0x00}));  // NMT reset communication, all nodes
  std::vector<std::uint32_t> boots;
  read_lines(2000, [&](const slcan::Line& l) {
    if (l.kind == slcan::LineKind::kFrame && (l.frame.id & 0x780) == 0x700 && l.frame.len == 1 &&
        l.frame.data[0] == 0) {
      boots.push_back(l.frame.id);
    }
    return boots.size() == 3;
  });
  ASSERT_EQ(boots.size(), 3U);
  // SDO upload of 1000h from node 1.
  send(frame(0x601, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));
  can::CanFrame resp;
  read_lines(2000, [&](const slcan::Line& l) {
    if (l.kind != slcan::LineKind::kFrame || l.frame.id != 0x581) return false;
    resp = l.frame;
    return true;
  });
  ASSERT_EQ(resp.id, 0x581U);
  EXPECT_EQ(resp.data[0], 0x43);
  EXPECT_EQ(resp.data[4], 0x92);
  EXPECT_EQ(resp.data[5], 0x01);
  EXPECT_EQ(resp.data[6], 0x02);
  EXPECT_EQ(resp.data[7], 0x00);
  send(frame(0x000, {0x01, 0x00}));  // NMT start
  send(frame(0x080, {}));            // SYNC
  std::vector<std::uint32_t> tpdos;
  read_lines(2000, [&](const slcan::Line& l) {
    if (l.kind == slcan::LineKind::kFrame &&
        ((l.frame.id & 0x780) == 0x180 || (l.frame.id & 0x780) == 0x280)) {
      tpdos.push_back(l.frame.id);
      const std::uint8_t want = (l.frame.id & 0x780) == 0x180 ? 7 : 6;
      EXPECT_EQ(l.frame.len, want);
    }
    return tpdos.size() == 6;
  });
  EXPECT_EQ(tpdos.size(), 6U);
  const std::string status = control("status");
  EXPECT_EQ(status.rfind("ok open=1 bitrate=1000000", 0), 0U) << status;
  EXPECT_NE(status.find("1:operational"), std::string::npos) << status;
}

TEST_F(SimDrivesProcess, ControlSocketStopsAHeartbeat) {
  open_channel();
  // 1017h = 10 ms on node 2.
  send(frame(0x602, {0x2B, 0x17, 0x10, 0x00, 10, 0, 0, 0}));
  int hb = 0;
  read_lines(2000, [&](const slcan::Line& l) {
    hb += l.kind == slcan::LineKind::kFrame && l.frame.id == 0x702 ? 1 : 0;
    return hb >= 5;
  });
  ASSERT_GE(hb, 5);
  EXPECT_EQ(control("heartbeat-stop 2"), "ok heartbeat-stop 2");
  frames_for(50);  // what was already on its way
  int after = 0;
  for (const auto& f : frames_for(200)) after += f.id == 0x702 ? 1 : 0;
  EXPECT_EQ(after, 0);
  EXPECT_EQ(control("heartbeat-start 2"), "ok heartbeat-start 2");
  int again = 0;
  for (const auto& f : frames_for(200)) again += f.id == 0x702 ? 1 : 0;
  EXPECT_GE(again, 5);
  EXPECT_EQ(control("emcy 1 0x2310"), "ok emcy 1 0x2310");
  can::CanFrame emcy;
  read_lines(2000, [&](const slcan::Line& l) {
    if (l.kind != slcan::LineKind::kFrame || l.frame.id != 0x081) return false;
    emcy = l.frame;
    return true;
  });
  EXPECT_EQ(emcy.id, 0x081U);
  EXPECT_EQ(emcy.len, 8);
  EXPECT_EQ(emcy.data[0], 0x10);
  EXPECT_EQ(emcy.data[1], 0x23);
  EXPECT_EQ(control("corrupt 0.5"), "ok corrupt 0.5");
  EXPECT_NE(control("status").find("corrupt=0.5"), std::string::npos);
  EXPECT_EQ(control("clear"), "ok clear");
  EXPECT_EQ(control("bogus").rfind("error: unknown command", 0), 0U);
  EXPECT_EQ(control("silent 42"), "error: no drive with node id 42");
}

int exit_code(const std::string& args) {
  const std::string cmd = std::string(SONOSERVO_HOST_BIN) + " sim drives " + args +
                          " --duration 0.2 --quiet >/dev/null 2>&1";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST(SimDrivesCommandLine, BadCommandLinesExit2) {
  EXPECT_EQ(exit_code("--protocol bogus"), 2);
  EXPECT_EQ(exit_code("--board /nonexistent.yaml"), 2);
  EXPECT_EQ(exit_code("--fault explode:1"), 2);
  EXPECT_EQ(exit_code("--fault corrupt:2"), 2);
  EXPECT_EQ(exit_code("--fault heartbeat-stop:9"), 2);  // sim3 has nodes 1…3
  EXPECT_EQ(exit_code("--fault exception:1:2"), 2);     // a Modbus fault
  EXPECT_EQ(exit_code("--protocol modbus --slcan-link /tmp/x"), 2);
  EXPECT_EQ(exit_code("--duration -1"), 2);
  EXPECT_EQ(exit_code("--no-such-option"), 2);
  // A board without simulation parameters.
  char tmpl[] = "/tmp/sonoservo-nosim-XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl;
  std::ifstream in(std::string(SONOSERVO_BOARDS_DIR) + "/sim3.yaml");
  std::ofstream out(dir + "/nosim.yaml");
  std::string line;
  bool in_sim = false;
  while (std::getline(in, line)) {
    if (line.rfind("bus: sim", 0) == 0) line = "bus: canopen";  // sim parameters then optional
    if (line.find("sim: {") != std::string::npos) in_sim = true;
    if (!in_sim) out << line << "\n";
    if (in_sim && line.find('}') != std::string::npos) in_sim = false;
  }
  out.close();
  EXPECT_EQ(exit_code("--board " + dir + "/nosim.yaml"), 2);
  // And a good one runs for its duration and exits 0.
  EXPECT_EQ(exit_code("--fault corrupt:0.01 --fault heartbeat-stop:2@0.1"), 0);
  std::filesystem::remove_all(dir);
}

#if SONOSERVO_HAVE_SIM_MODBUS
TEST(SimDrivesModbus, ServesOnAnyPortAndAnswersTheControlSocket) {
  char tmpl[] = "/tmp/sonoservo-simmb-XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl;
  ChildProcess child;
  std::string err;
  ASSERT_TRUE(child.start(
      {SONOSERVO_HOST_BIN, "sim", "drives", "--protocol", "modbus", "--modbus-listen",
       "127.0.0.1:0", "--ready-file", dir + "/ready", "--control", dir + "/control", "--quiet"},
      err))
      << err;
  int port = 0;
  for (int i = 0; i < 500 && port == 0; ++i) {
    std::ifstream f(dir + "/ready");
    if (!(f >> port)) port = 0;
    if (port == 0) ::usleep(10'000);
  }
  EXPECT_GT(port, 0);
  const int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, (dir + "/control").c_str(), sizeof(addr.sun_path) - 1);
  ASSERT_EQ(::connect(s, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)), 0);
  const std::string cmd = "silent 2\nheartbeat-stop 2\n";
  (void)::send(s, cmd.data(), cmd.size(), 0);
  std::string reply;
  const std::int64_t end = mono_ms() + 2000;
  while (mono_ms() < end && std::count(reply.begin(), reply.end(), '\n') < 2) {
    pollfd p{s, POLLIN, 0};
    char c = 0;
    if (::poll(&p, 1, 50) > 0 && ::recv(s, &c, 1, 0) == 1) reply += c;
  }
  ::close(s);
  EXPECT_EQ(reply.rfind("ok silent 2\nerror: ", 0), 0U) << reply;
  EXPECT_EQ(child.stop(3000), 0);
  std::filesystem::remove_all(dir);
}
#endif

}  // namespace
}  // namespace sonoservo::host
