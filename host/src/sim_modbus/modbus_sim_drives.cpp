// The server side of the simulated Modbus drives: one libmodbus TCP context listening on
// loopback, one client at a time, requests dispatched to a unit by the unit id of the MBAP
// header, and the plant stepped in real time on the same thread (ppoll waits up to the next
// plant step or the next delayed answer).
#include "sim_modbus/modbus_sim_drives.hpp"

#include <modbus/modbus.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <mutex>
#include <thread>

#include "modbus/modbus_endpoint.hpp"
#include "sim_modbus/sim_drive_units.hpp"

namespace sonoservo::host {

namespace {

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::uint16_t be16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}

struct UnitFaults {
  bool silent = false;
  std::uint8_t exception = 0;  ///< 0: none
};

}  // namespace

struct ModbusSimDrives::Impl {
  Impl(const Board& b, ModbusSimConfig c) : board(b), cfg(std::move(c)), units(b, cfg.word_order) {}

  Board board;
  ModbusSimConfig cfg;

  mutable std::mutex m;  // guards units, faults, delay_ms, disconnect_requested
  SimDriveUnits units;
  std::array<UnitFaults, fw::kMaxJoints> faults{};
  std::int32_t delay_ms = 0;
  bool disconnect_requested = false;

  modbus_t* ctx = nullptr;
  modbus_mapping_t* mapping = nullptr;
  int listen_fd = -1;
  int client_fd = -1;
  std::uint16_t port = 0;
  std::atomic<bool> running{false};
  std::thread thread;
  std::atomic<std::uint64_t> served{0};
  std::atomic<std::uint64_t> refused{0};

  // A delayed answer (kDelay): the query, and when to answer it.
  std::array<std::uint8_t, MODBUS_TCP_MAX_ADU_LENGTH> pending{};
  int pending_len = 0;
  std::int64_t pending_due_ns = 0;

  void run();
  void on_query(const std::uint8_t* q, int len);
  void answer(const std::uint8_t* q, int len);
  void close_client() {
    if (client_fd >= 0) modbus_close(ctx);
    client_fd = -1;
    pending_len = 0;
  }
};

ModbusSimDrives::ModbusSimDrives(const Board& board, ModbusSimConfig cfg)
    : impl_(std::make_unique<Impl>(board, std::move(cfg))) {}

ModbusSimDrives::~ModbusSimDrives() {
  stop();
}

bool ModbusSimDrives::start(std::string& error) {
  Impl& s = *impl_;
  if (s.running.load()) return true;
  fw::modbus::TcpEndpoint ep;
  if (!fw::modbus::parse_tcp_endpoint(s.cfg.listen, ep)) {
    error = "modbus sim: listen address \"" + s.cfg.listen + "\" is not host:port";
    return false;
  }
  const std::string host(ep.host);
  const std::string service = std::to_string(ep.port);
  if (s.ctx == nullptr) s.ctx = modbus_new_tcp_pi(host.c_str(), service.c_str());
  if (s.ctx == nullptr) {
    error = std::string("modbus sim: ") + modbus_strerror(errno);
    return false;
  }
  // Registers 0 .. kRegisterCount−1; the unit's image is copied in before each answer.
  if (s.mapping == nullptr) s.mapping = modbus_mapping_new(0, 0, fw::modbus::kRegisterCount, 0);
  s.listen_fd = modbus_tcp_pi_listen(s.ctx, 1);
  if (s.listen_fd < 0) {
    error = "modbus sim: cannot listen on " + s.cfg.listen + ": " + modbus_strerror(errno);
    return false;
  }
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  if (getsockname(s.listen_fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    if (addr.ss_family == AF_INET) {
      s.port = ntohs(reinterpret_cast<const sockaddr_in*>(&addr)->sin_port);
    } else if (addr.ss_family == AF_INET6) {
      s.port = ntohs(reinterpret_cast<const sockaddr_in6*>(&addr)->sin6_port);
    }
  }
  s.running.store(true);
  s.thread = std::thread([&s] { s.run(); });
  return true;
}

void ModbusSimDrives::stop() {
  Impl& s = *impl_;
  s.running.store(false);
  if (s.thread.joinable()) s.thread.join();
  s.close_client();
  if (s.listen_fd >= 0) ::close(s.listen_fd);
  s.listen_fd = -1;
  if (s.mapping != nullptr) modbus_mapping_free(s.mapping);
  s.mapping = nullptr;
  if (s.ctx != nullptr) modbus_free(s.ctx);
  s.ctx = nullptr;
}

std::uint16_t ModbusSimDrives::port() const {
  return impl_->port;
}

void ModbusSimDrives::inject(ModbusSimFault fault, std::size_t joint, std::int32_t value) {
  Impl& s = *impl_;
  const std::lock_guard lock(s.m);
  const bool valid = joint < s.units.n_joints();
  switch (fault) {
    case ModbusSimFault::kNone:
      for (std::size_t j = 0; j < s.units.n_joints(); ++j) {
        s.faults[j] = UnitFaults{};
        s.units.clear_drive_fault(j);
      }
      s.delay_ms = 0;
      s.disconnect_requested = false;
      break;
    case ModbusSimFault::kSilent:
      if (valid) s.faults[joint].silent = true;
      break;
    case ModbusSimFault::kException:
      if (valid) s.faults[joint].exception = static_cast<std::uint8_t>(value == 0 ? 4 : value);
      break;
    case ModbusSimFault::kDelay:
      s.delay_ms = value < 0 ? 0 : value;
      break;
    case ModbusSimFault::kDisconnect:
      s.disconnect_requested = true;
      break;
    case ModbusSimFault::kDriveFault:
      if (valid) s.units.set_drive_fault(joint, static_cast<std::uint16_t>(value));
      break;
  }
}

std::uint64_t ModbusSimDrives::requests_served() const {
  return impl_->served.load();
}

std::uint64_t ModbusSimDrives::requests_refused() const {
  return impl_->refused.load();
}

double ModbusSimDrives::true_position(std::size_t joint) const {
  const std::lock_guard lock(impl_->m);
  return joint < impl_->units.n_joints() ? impl_->units.true_position(joint) : 0.0;
}

void ModbusSimDrives::Impl::answer(const std::uint8_t* q, int len) {
  const int hl = modbus_get_header_length(ctx);
  const std::uint8_t unit = q[hl - 1];
  const std::uint8_t fc = q[hl];
  const std::lock_guard lock(m);
  const int j = units.joint_of_unit(unit);
  if (j < 0) {  // no such drive behind this "gateway"
    refused.fetch_add(1);
    modbus_reply_exception(ctx, q, MODBUS_EXCEPTION_GATEWAY_TARGET);
    return;
  }
  const auto ju = static_cast<std::size_t>(j);
  if (faults[ju].silent) {
    refused.fetch_add(1);
    return;
  }
  if (faults[ju].exception != 0) {
    refused.fetch_add(1);
    modbus_reply_exception(ctx, q, faults[ju].exception);
    return;
  }
  // Writes only to the command block, with the joint's own mode.
  bool is_write = false;
  std::uint16_t addr = 0;
  std::uint16_t count = 0;
  std::array<std::uint16_t, fw::modbus::kRegisterCount> values{};
  const std::uint8_t* data = nullptr;
  if (fc == MODBUS_FC_WRITE_SINGLE_REGISTER && len >= hl + 5) {
    is_write = true;
    addr = be16(q + hl + 1);
    count = 1;
    data = q + hl + 3;
  } else if (fc == MODBUS_FC_WRITE_MULTIPLE_REGISTERS && len >= hl + 6) {
    is_write = true;
    addr = be16(q + hl + 1);
    count = be16(q + hl + 3);
    data = q + hl + 6;
  } else if (fc == MODBUS_FC_WRITE_AND_READ_REGISTERS && len >= hl + 10) {
    is_write = true;
    addr = be16(q + hl + 5);
    count = be16(q + hl + 7);
    data = q + hl + 10;
  }
  if (is_write) {
    if (count > values.size() || data + std::size_t{2} * count > q + len) {
      refused.fetch_add(1);
      modbus_reply_exception(ctx, q, MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE);
      return;
    }
    for (std::size_t k = 0; k < count; ++k) values[k] = be16(data + 2 * k);
    const std::uint8_t ex = units.check_write(ju, addr, count, values.data());
    if (ex != 0) {
      refused.fetch_add(1);
      modbus_reply_exception(ctx, q, ex);
      return;
    }
  }
  RegisterImage& img = units.image(ju);
  std::memcpy(mapping->tab_registers, img.data(), sizeof img);
  served.fetch_add(1);  // counted first: the client may look as soon as the answer is out
  if (modbus_reply(ctx, q, len, mapping) < 0) return;
  if (is_write) {
    for (std::size_t k = 0; k < count; ++k) img[addr + k] = mapping->tab_registers[addr + k];
    units.command_written(ju);
  }
}

void ModbusSimDrives::Impl::on_query(const std::uint8_t* q, int len) {
  std::int32_t delay = 0;
  {
    const std::lock_guard lock(m);
    delay = delay_ms;
  }
  if (delay > 0) {
    std::memcpy(pending.data(), q, static_cast<std::size_t>(len));
    pending_len = len;
    pending_due_ns = now_ns() + static_cast<std::int64_t>(delay) * 1'000'000;
    return;
  }
  answer(q, len);
}

void ModbusSimDrives::Impl::run() {
  const std::int64_t step_ns = cfg.plant_step_ns > 0 ? cfg.plant_step_ns : 1'000'000;
  std::int64_t next_step = now_ns() + step_ns;
  std::array<std::uint8_t, MODBUS_TCP_MAX_ADU_LENGTH> query{};
  while (running.load()) {
    std::int64_t now = now_ns();
    if (now >= next_step) {
      const std::lock_guard lock(m);
      int steps = 0;
      while (now >= next_step && steps++ < 100) {
        units.step(step_ns);
        next_step += step_ns;
      }
      if (now >= next_step) next_step = now + step_ns;  // far behind: drop the backlog
    }
    if (pending_len > 0 && now >= pending_due_ns) {
      answer(pending.data(), pending_len);
      pending_len = 0;
    }
    bool drop = false;
    {
      const std::lock_guard lock(m);
      if (disconnect_requested && client_fd >= 0) {
        disconnect_requested = false;
        drop = true;
      }
    }
    if (drop) close_client();

    pollfd pfd{};
    pfd.events = POLLIN;
    pfd.fd = client_fd >= 0 ? (pending_len > 0 ? -1 : client_fd) : listen_fd;
    std::int64_t wake = next_step;
    if (pending_len > 0 && pending_due_ns < wake) wake = pending_due_ns;
    now = now_ns();
    const std::int64_t wait_ns = wake > now ? wake - now : 0;
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(wait_ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(wait_ns % 1'000'000'000);
    const int rc = ppoll(&pfd, 1, &ts, nullptr);
    if (rc <= 0 || (pfd.revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
    if (pfd.fd == listen_fd) {
      int s = listen_fd;
      if (modbus_tcp_pi_accept(ctx, &s) >= 0) {
        client_fd = modbus_get_socket(ctx);
        const int one = 1;
        setsockopt(client_fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      }
      continue;
    }
    const int len = modbus_receive(ctx, query.data());
    if (len < 0) {
      close_client();  // the client went away (or sent garbage): wait for the next one
    } else if (len > 0) {
      on_query(query.data(), len);
    }
  }
}

}  // namespace sonoservo::host
