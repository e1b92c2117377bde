#include "board/board_bus.hpp"

#include <cmath>
#include <string>

#include "board/yaml_reader.hpp"

namespace sonoservo::fw::board_yaml {
namespace {

std::int64_t ms_field(const Map& m, std::string_view key, std::int64_t fallback_ns, double lo_ms,
                      double hi_ms) {
  const auto v = m.opt(key);
  if (!v) return fallback_ns;
  return std::llround(v->in_range(v->number(), lo_ms, hi_ms, " ms") * 1e6);
}

template <std::size_t N>
void read_device(const Map& m, FixedName<N>& out) {
  const auto v = m.opt("device");
  if (!v) return;
  const std::string text = v->text();
  if (text.empty()) v->fail("must not be empty");
  for (const char c : text) {
    if (c <= ' ' || c > '~') v->fail("no spaces or control characters (got '" + text + "')");
  }
  if (!out.assign(text)) {
    v->fail("longer than " + std::to_string(N) + " characters (got " + std::to_string(text.size()) +
            ")");
  }
}

void read_canopen(const Map& top, Board& b) {
  const Map m = top.map("canopen");
  m.allow({"transport", "device", "bitrate", "tty_baud", "sdo_timeout_ms", "boot_timeout_ms",
           "enable_timeout_ms", "heartbeat_producer_ms", "homing", "sync_divider", "tpdo2_every"});
  CanopenConfig& c = b.canopen;
  if (const auto t = m.opt("transport")) {
    constexpr CanTransportKind kKinds[] = {CanTransportKind::kSlcan, CanTransportKind::kSocketcan,
                                           CanTransportKind::kGsUsb};
    c.transport = kKinds[t->choice({"slcan", "socketcan", "gs_usb"})];
  }
  read_device(m, c.device);
  if (const auto v = m.opt("bitrate")) {
    const std::int64_t r = v->integer(10'000, 1'000'000);
    constexpr std::int64_t kRates[] = {10'000,  20'000,  50'000,  100'000,  125'000,
                                       250'000, 500'000, 800'000, 1'000'000};
    bool ok = false;
    for (const std::int64_t k : kRates) ok = ok || k == r;
    if (!ok) {
      v->fail(
          "must be a CiA 301 bit rate: 10000, 20000, 50000, 100000, 125000, 250000, 500000, "
          "800000 or 1000000 (got " +
          std::to_string(r) + ")");
    }
    c.bitrate_bps = static_cast<std::uint32_t>(r);
  }
  if (const auto v = m.opt("tty_baud")) {
    c.tty_baud = static_cast<std::uint32_t>(v->integer(9600, 4'000'000));
  }
  c.sdo_timeout_ns = ms_field(m, "sdo_timeout_ms", c.sdo_timeout_ns, 1.0, 10'000.0);
  c.boot_timeout_ns = ms_field(m, "boot_timeout_ms", c.boot_timeout_ns, 10.0, 60'000.0);
  c.enable_timeout_ns = ms_field(m, "enable_timeout_ms", c.enable_timeout_ns, 10.0, 60'000.0);
  c.heartbeat_producer_ns =
      ms_field(m, "heartbeat_producer_ms", c.heartbeat_producer_ns, 1.0, 10'000.0);
  if (const auto v = m.opt("sync_divider")) {
    c.sync_divider = static_cast<std::uint8_t>(v->integer(1, 240));
  }
  if (const auto v = m.opt("tpdo2_every"))
    c.tpdo2_every = static_cast<std::uint8_t>(v->integer(1, 240));
  if (m.has("homing")) {
    const Map h = m.map("homing");
    h.allow({"method", "drive_method", "timeout_ms"});
    c.homing =
        h.get("method").choice({"none", "drive"}) == 0 ? HomingKind::kNone : HomingKind::kDrive;
    if (c.homing == HomingKind::kDrive) {
      if (const auto dm = h.opt("drive_method")) {
        c.homing_method = static_cast<std::int8_t>(dm->integer(-128, 127));
      }
      c.homing_timeout_ns = ms_field(h, "timeout_ms", c.homing_timeout_ns, 100.0, 600'000.0);
    } else {
      h.allow({"method"}, "homing method none");
    }
  }
  // The drives must beat well inside the watchdog, or it fires between two healthy beats.
  if (c.heartbeat_producer_ns * 2 > b.watchdogs.drive_heartbeat_ns) {
    const Value v = m.has("heartbeat_producer_ms")
                        ? m.get("heartbeat_producer_ms")
                        : Value{&m.ctx(), YAML::Node(),
                                child_path(m.path(), "heartbeat_producer_ms"), m.key_mark("")};
    v.fail("heartbeat_producer_ms (" + fmt(static_cast<double>(c.heartbeat_producer_ns) * 1e-6) +
           ") must be at most half of watchdogs.drive_heartbeat_ms (" +
           fmt(static_cast<double>(b.watchdogs.drive_heartbeat_ns) * 1e-6) + ")");
  }
}

void read_modbus(const Map& top, Board& b) {
  const Map m = top.map("modbus");
  m.allow({"transport", "device", "baud", "parity", "stop_bits", "word_order", "timeout_ms",
           "reconnect_ms", "rate_divider"});
  ModbusConfig& c = b.modbus;
  if (const auto t = m.opt("transport")) {
    c.transport = t->choice({"tcp", "rtu"}) == 0 ? ModbusTransport::kTcp : ModbusTransport::kRtu;
  }
  read_device(m, c.device);
  if (const auto v = m.opt("baud"))
    c.baud = static_cast<std::uint32_t>(v->integer(1200, 4'000'000));
  if (const auto v = m.opt("parity")) {
    constexpr char kParity[] = {'N', 'E', 'O'};
    c.parity = kParity[v->choice({"none", "even", "odd"})];
  }
  if (const auto v = m.opt("stop_bits")) c.stop_bits = static_cast<std::uint8_t>(v->integer(1, 2));
  if (const auto v = m.opt("word_order")) {
    c.word_order =
        v->choice({"high_first", "low_first"}) == 0 ? WordOrder::kHighFirst : WordOrder::kLowFirst;
  }
  c.timeout_ns = ms_field(m, "timeout_ms", c.timeout_ns, 1.0, 10'000.0);
  c.reconnect_ns = ms_field(m, "reconnect_ms", c.reconnect_ns, 10.0, 60'000.0);
  if (const auto v = m.opt("rate_divider")) {
    c.rate_divider = static_cast<std::uint32_t>(v->integer(1, 1000));
  }
}

}  // namespace

void read_bus_sections(const Map& top, Board& b) {
  if (top.has("canopen")) read_canopen(top, b);
  if (top.has("modbus")) read_modbus(top, b);
}

}  // namespace sonoservo::fw::board_yaml
