#include "bus/bus_stack.hpp"

#include <time.h>

#include <cerrno>

#include "bus/sim_bus.hpp"
#include "can/io/make_transport.hpp"
#include "can/transport_spec.hpp"
#include "canopen/bus_clock.hpp"
#include "canopen/canopen_bus.hpp"
#include "modbus/io/modbus_bus.hpp"

namespace sonoservo::fw {
namespace {

/// CLOCK_MONOTONIC and a sleep for the CANopen start-up sequence (before the loop).
class MonotonicClock final : public canopen::BusClock {
 public:
  std::int64_t now_ns() override {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }
  void sleep_ns(std::int64_t ns) override {
    if (ns <= 0) return;
    timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
    while (::nanosleep(&ts, &ts) != 0 && errno == EINTR) {
    }
  }
};

std::string board_can_spec(const Board& b) {
  const CanopenConfig& c = b.canopen;
  switch (c.transport) {
    case CanTransportKind::kSlcan:
      return "slcan:" + std::string(c.device.view()) + "@" + std::to_string(c.tty_baud);
    case CanTransportKind::kSocketcan:
      return "socketcan:" + std::string(c.device.view());
    case CanTransportKind::kGsUsb:
      return c.device.size == 0 ? std::string("gs_usb") : "gs_usb:" + std::string(c.device.view());
  }
  return {};
}

}  // namespace

BusStack::BusStack() = default;
BusStack::~BusStack() {
  bus_.reset();  // the bus first: it may still talk through the transport
  if (transport_) transport_->close();
}

bool BusStack::build(const Board& board, const JointVector& q0, const BusOptions& opt,
                     std::string& error) {
  const std::string name(board.name.view());
  switch (board.bus) {
    case BusType::kSim: {
      if (!board.has_sim) {
        error = "board '" + name + "': bus sim needs simulation parameters on every joint";
        return false;
      }
      auto sim = std::make_unique<SimBus>(board, q0);
      sim_ = sim.get();
      bus_ = std::move(sim);
      description_ = "simulated joints";
      break;
    }
    case BusType::kCanopen: {
      const std::string text = opt.can_spec.empty() ? board_can_spec(board) : opt.can_spec;
      if (opt.can_spec.empty() && board.canopen.device.size == 0 &&
          board.canopen.transport != CanTransportKind::kGsUsb) {
        error = "board '" + name + "': bus canopen needs canopen.device in the board file or --can";
        return false;
      }
      const auto spec = can::parse_transport_spec(text, error);
      if (!spec) return false;
      transport_ = can::make_transport(*spec, board.canopen.bitrate_bps, error);
      if (!transport_) return false;
      if (!opt.can_log.empty()) {
        transport_ = can::with_candump_log(std::move(transport_), opt.can_log, error);
        if (!transport_) return false;
      }
      if (!transport_->open(error)) return false;
      clock_ = std::make_unique<MonotonicClock>();
      canopen::CanopenOptions co;
      co.sync_divider = board.canopen.sync_divider;
      co.tpdo2_every = board.canopen.tpdo2_every;
      auto bus = std::make_unique<canopen::CanopenBus>(board, *transport_, *clock_, co);
      canopen_ = bus.get();
      bus_ = std::move(bus);
      description_ = "CANopen on " + can::to_string(*spec) + " at " +
                     std::to_string(board.canopen.bitrate_bps / 1000) + " kbit/s (" +
                     std::to_string(board.n_joints) + " drives)";
      break;
    }
    case BusType::kModbus: {
      Board b = board;
      if (!opt.modbus.empty()) {
        b.modbus.transport =
            opt.modbus.front() == '/' ? ModbusTransport::kRtu : ModbusTransport::kTcp;
        if (!b.modbus.device.assign(opt.modbus)) {
          error = "--modbus '" + opt.modbus + "': longer than 96 characters";
          return false;
        }
      }
      if (b.modbus.device.size == 0) {
        error =
            "board '" + name + "': bus modbus needs modbus.device in the board file or --modbus";
        return false;
      }
      auto bus = std::make_unique<ModbusBus>(b, opt.io_priority);
      modbus_ = bus.get();
      bus_ = std::move(bus);
      description_ =
          std::string("Modbus ") + (b.modbus.transport == ModbusTransport::kTcp ? "TCP " : "RTU ") +
          std::string(b.modbus.device.view()) + " (" + std::to_string(b.n_joints) + " drives)";
      break;
    }
  }
  if (!bus_->init(error)) {
    bus_.reset();
    sim_ = nullptr;
    canopen_ = nullptr;
    modbus_ = nullptr;
    return false;
  }
  if (canopen_ != nullptr) warnings_ = canopen_->warnings();
  if (modbus_ != nullptr) warnings_ = modbus_->warning();
  return true;
}

bool BusStack::io_priority_refused() const {
  return modbus_ != nullptr && modbus_->io_priority_refused();
}

void BusStack::shutdown(std::int64_t period_ns, int cycles) {
  if (!bus_ || sim_ != nullptr) return;
  bus_->disable();
  MonotonicClock clock;
  for (int i = 0; i < cycles; ++i) {
    const std::int64_t now = clock.now_ns();
    bus_->begin_cycle(now);
    bus_->end_cycle(now);
    clock.sleep_ns(period_ns);
  }
  if (canopen_ != nullptr) canopen_->send_nmt(canopen::NmtCommand::kPreOperational);
}

std::string BusStack::summary() const {
  auto n = [](std::uint64_t v) { return std::to_string(v); };
  if (canopen_ != nullptr && transport_ != nullptr) {
    const can::TransportCounters& t = transport_->counters();
    const canopen::MasterCounters& m = canopen_->master().counters();
    return "can " + transport_->name() + ": " + n(t.tx_frames) + " frames sent (" +
           n(t.tx_dropped) + " refused), " + n(t.rx_frames) + " received, " + n(t.rx_malformed) +
           " malformed on the wire, " + n(t.rx_overflow) + " lost to overflow, " +
           n(t.error_frames) + " error frames, " + n(t.bus_off) +
           " bus-off; canopen: " + n(m.frames_handled) + " frames handled, " + n(m.malformed) +
           " malformed, " + n(m.unknown_ignored) + " unknown ignored, " + n(m.emcy_received) +
           " EMCY";
  }
  if (modbus_ != nullptr) {
    const modbus::ModbusCounters c = modbus_->counters();
    return "modbus: " + n(c.rounds) + " rounds (median " +
           n(static_cast<std::uint64_t>(c.round_p50_ns / 1000)) + " us, max " +
           n(static_cast<std::uint64_t>(c.round_max_ns / 1000)) + " us), " + n(c.timeouts) +
           " timeouts, " + n(c.exceptions) + " exceptions, " + n(c.protocol_errors) +
           " malformed answers, " + n(c.disconnects) + " disconnects, " + n(c.reconnects) +
           " reconnections";
  }
  return {};
}

}  // namespace sonoservo::fw
