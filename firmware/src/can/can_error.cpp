#include "can/can_error.hpp"

#include <cstdio>
#include <cstring>

namespace sonoservo::can::err {
namespace {

/// Appends `text` at out[n], keeping room for the NUL; returns the new length.
std::size_t append(std::span<char> out, std::size_t n, const char* text) {
  if (out.empty()) return 0;
  const std::size_t room = out.size() - 1;
  while (*text != '\0' && n < room) out[n++] = *text++;
  out[n] = '\0';
  return n;
}

struct ClassName {
  std::uint32_t bit;
  const char* text;
};

constexpr ClassName kClassNames[] = {
    {kTxTimeout, "tx timeout"},
    {kLostArb, "lost arbitration"},
    {kProt, "protocol violation"},
    {kTrx, "transceiver problem"},
    {kAck, "no ack"},
    {kBusError, "bus error"},
};

}  // namespace

ErrorInfo classify(const CanFrame& f) {
  ErrorInfo info;
  if (!f.error) return info;
  info.classes = f.id & kAllClasses;
  const std::uint8_t crtl = (info.classes & kCrtl) != 0 ? f.data[1] : 0;
  info.tx_errors = f.data[6];
  info.rx_errors = f.data[7];
  info.rx_overflow = (crtl & kCrtlRxOverflow) != 0;
  if ((info.classes & kBusOff) != 0) {
    info.state = BusState::kBusOff;
    info.bus_off = true;
    // Two branches set kActive on purpose: the chain's order is the classes' precedence.
    // NOLINTNEXTLINE(bugprone-branch-clone)
  } else if ((info.classes & kRestarted) != 0) {
    info.state = BusState::kActive;
  } else if ((crtl & (kCrtlRxPassive | kCrtlTxPassive)) != 0) {
    info.state = BusState::kPassive;
  } else if ((crtl & (kCrtlRxWarning | kCrtlTxWarning)) != 0) {
    info.state = BusState::kWarning;
  } else if ((crtl & kCrtlActive) != 0) {
    info.state = BusState::kActive;
  } else if ((info.classes & kCnt) != 0) {
    const unsigned worst = info.tx_errors > info.rx_errors ? info.tx_errors : info.rx_errors;
    info.state = worst >= kPassiveThreshold   ? BusState::kPassive
                 : worst >= kWarningThreshold ? BusState::kWarning
                                              : BusState::kActive;
  }
  return info;
}

void apply(const CanFrame& f, BusState& state, TransportCounters& counters) {
  if (!f.error) return;
  ++counters.error_frames;
  const ErrorInfo info = classify(f);
  if (info.rx_overflow) ++counters.rx_overflow;
  if (info.bus_off && state != BusState::kBusOff) ++counters.bus_off;
  if (info.state) state = *info.state;
}

const char* state_name(BusState s) {
  switch (s) {
    case BusState::kActive:
      return "active";
    case BusState::kWarning:
      return "warning";
    case BusState::kPassive:
      return "passive";
    case BusState::kBusOff:
      return "bus-off";
    case BusState::kClosed:
      return "closed";
  }
  return "?";
}

std::size_t describe(const CanFrame& f, std::span<char> out) {
  if (out.empty()) return 0;
  out[0] = '\0';
  if (!f.error) return append(out, 0, "not an error frame");
  const ErrorInfo info = classify(f);
  std::size_t n = 0;
  bool first = true;
  const auto item = [&](const char* text) {
    if (!first) n = append(out, n, ", ");
    n = append(out, n, text);
    first = false;
  };
  if (info.bus_off) item("bus-off");
  if ((info.classes & kRestarted) != 0) item("controller restarted");
  const std::uint8_t crtl = (info.classes & kCrtl) != 0 ? f.data[1] : 0;
  if ((crtl & kCrtlTxPassive) != 0) item("tx error passive");
  if ((crtl & kCrtlRxPassive) != 0) item("rx error passive");
  if ((crtl & kCrtlTxWarning) != 0) item("tx error warning");
  if ((crtl & kCrtlRxWarning) != 0) item("rx error warning");
  if ((crtl & kCrtlActive) != 0) item("back to error active");
  if (info.rx_overflow) item("rx overflow");
  if ((crtl & kCrtlTxOverflow) != 0) item("tx overflow");
  if ((info.classes & kCrtl) != 0 && crtl == 0) item("controller problem");
  for (const ClassName& c : kClassNames) {
    if ((info.classes & c.bit) != 0) item(c.text);
  }
  if (first) item("error frame");
  std::array<char, 48> counters{};
  std::snprintf(counters.data(), counters.size(), "; tx errors %u, rx errors %u",
                static_cast<unsigned>(info.tx_errors), static_cast<unsigned>(info.rx_errors));
  return append(out, n, counters.data());
}

}  // namespace sonoservo::can::err
