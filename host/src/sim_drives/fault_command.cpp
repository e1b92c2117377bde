#include "sim_drives/fault_command.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <vector>

namespace sonoservo::host::sim_drives {
namespace {

struct KindName {
  const char* name;
  FaultKind kind;
  int args;  ///< required arguments (drive-fault: 1 or 2)
};

constexpr std::array<KindName, 13> kKinds{{
    {"heartbeat-stop", FaultKind::kHeartbeatStop, 1},
    {"heartbeat-start", FaultKind::kHeartbeatStart, 1},
    {"emcy", FaultKind::kEmcy, 2},
    {"silent", FaultKind::kSilent, 1},
    {"answer", FaultKind::kAnswer, 1},
    {"drive-fault", FaultKind::kDriveFault, 1},
    {"corrupt", FaultKind::kCorrupt, 1},
    {"truncate", FaultKind::kTruncate, 1},
    {"delay", FaultKind::kDelay, 1},
    {"exception", FaultKind::kException, 2},
    {"disconnect", FaultKind::kDisconnect, 0},
    {"clear", FaultKind::kClear, 0},
    {"status", FaultKind::kStatus, 0},
}};

std::vector<std::string_view> split_words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r' || s[i] == '\n')) ++i;
    const std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r' && s[i] != '\n') ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
  return out;
}

bool parse_uint(std::string_view s, std::uint32_t max, std::uint32_t& out) {
  int base = 10;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    s.remove_prefix(2);
    base = 16;
  }
  std::uint32_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v, base);
  if (r.ec != std::errc{} || r.ptr != s.data() + s.size() || v > max) return false;
  out = v;
  return true;
}

bool parse_double(std::string_view s, double& out) {
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc{} || r.ptr != s.data() + s.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

/// Concatenation without operator+ chains (GCC 12 -O3 warns falsely on them, -Wrestrict).
std::string cat(std::initializer_list<std::string_view> parts) {
  std::string out;
  for (const std::string_view p : parts) out.append(p);
  return out;
}

/// A number as printf's %g writes it (0.05, 5, 1e-06).
std::string num(double v) {
  std::array<char, 32> b{};
  std::snprintf(b.data(), b.size(), "%g", v);
  return b.data();
}

std::string hex16(std::uint32_t v) {
  std::array<char, 8> b{};
  std::snprintf(b.data(), b.size(), "0x%04X", v & 0xFFFFU);
  return b.data();
}

}  // namespace

bool parse_fault_command(std::string_view line, FaultCommand& out, std::string& error) {
  const std::vector<std::string_view> w = split_words(line);
  if (w.empty()) {
    error = "empty command";
    return false;
  }
  const KindName* k = nullptr;
  for (const KindName& kn : kKinds) {
    if (w[0] == kn.name) k = &kn;
  }
  if (k == nullptr) {
    error = cat({"unknown command '", w[0],
                 "' (heartbeat-stop, heartbeat-start, emcy, silent, answer, drive-fault, corrupt, "
                 "truncate, delay, exception, disconnect, clear, status)"});
    return false;
  }
  const std::size_t nargs = w.size() - 1;
  const bool optional_code = k->kind == FaultKind::kDriveFault;
  if (nargs != static_cast<std::size_t>(k->args) && !(optional_code && nargs == 2)) {
    error = cat({k->name, ": expected ", std::to_string(k->args), optional_code ? " or 2" : "",
                 " argument(s), got ", std::to_string(nargs)});
    return false;
  }
  FaultCommand c;
  c.kind = k->kind;
  switch (k->kind) {
    case FaultKind::kCorrupt:
    case FaultKind::kTruncate:
      if (!parse_double(w[1], c.amount) || c.amount < 0.0 || c.amount > 1.0) {
        error = cat({k->name, ": probability must be 0 … 1 (got '", w[1], "')"});
        return false;
      }
      break;
    case FaultKind::kDelay:
      if (!parse_double(w[1], c.amount) || c.amount < 0.0 || c.amount > 1000.0) {
        error = cat({"delay: milliseconds must be 0 … 1000 (got '", w[1], "')"});
        return false;
      }
      break;
    case FaultKind::kDisconnect:
    case FaultKind::kClear:
    case FaultKind::kStatus:
      break;
    default: {
      std::uint32_t node = 0;
      if (!parse_uint(w[1], 127, node) || node == 0) {
        error = cat({k->name, ": node must be 1 … 127 (got '", w[1], "')"});
        return false;
      }
      c.node = static_cast<std::uint8_t>(node);
      if (nargs == 2 && !parse_uint(w[2], 0xFFFF, c.code)) {
        error = cat({k->name, ": code must be 0 … 0xFFFF (got '", w[2], "')"});
        return false;
      }
      if (k->kind == FaultKind::kDriveFault && nargs == 1) c.code = 0x2310;
      break;
    }
  }
  out = c;
  return true;
}

bool parse_fault_spec(std::string_view spec, ScheduledFault& out, std::string& error) {
  ScheduledFault f;
  const std::size_t at = spec.find('@');
  if (at != std::string_view::npos) {
    if (!parse_double(spec.substr(at + 1), f.at_s) || f.at_s < 0.0) {
      error = cat({"'", spec, "': time after '@' must be seconds ≥ 0"});
      return false;
    }
    spec = spec.substr(0, at);
  }
  std::string words(spec);
  for (char& ch : words) {
    if (ch == ':') ch = ' ';
  }
  if (!parse_fault_command(words, f.command, error)) {
    error = cat({"'", spec, "': ", error});
    return false;
  }
  if (f.command.kind == FaultKind::kStatus) {
    error = "'status' is a control-socket query, not a fault";
    return false;
  }
  out = f;
  return true;
}

std::string status_line(DriveNetwork& net, const SlcanAdapter& adapter) {
  std::string s = cat({"ok open=", adapter.is_open() ? "1" : "0",
                       " bitrate=", std::to_string(adapter.bitrate_bps()), " nodes="});
  for (std::size_t i = 0; i < net.size(); ++i) {
    const Cia402Drive& d = net.drive(i);
    const char* nmt = "boot";
    switch (d.nmt()) {
      case canopen::NmtState::kOperational:
        nmt = "operational";
        break;
      case canopen::NmtState::kPreOperational:
        nmt = "pre-operational";
        break;
      case canopen::NmtState::kStopped:
        nmt = "stopped";
        break;
      case canopen::NmtState::kBootUp:
        break;
    }
    if (i > 0) s += ',';
    s += cat({std::to_string(d.config().node_id), ":", nmt, ":", state_name(d.state())});
    if (d.heartbeat_stopped()) s += ":no-heartbeat";
    if (d.silent()) s += ":silent";
  }
  const SlcanAdapterCounters& a = adapter.counters();
  s += cat({" frames_in=", std::to_string(a.frames_to_bus),
            " frames_out=", std::to_string(a.frames_to_host),
            " malformed=", std::to_string(adapter.decoder_counters().malformed),
            " sdo=", std::to_string(net.sdo_transfers()),
            " corrupt=", num(adapter.faults().corrupt_probability),
            " truncate=", num(adapter.faults().truncate_probability),
            " delay_ms=", num(static_cast<double>(adapter.faults().delay_ns) * 1e-6)});
  return s;
}

std::string apply_fault(const FaultCommand& cmd, DriveNetwork& net, SlcanAdapter& adapter,
                        std::int64_t now_ns) {
  SlcanFaults f = adapter.faults();
  switch (cmd.kind) {
    case FaultKind::kCorrupt:
      f.corrupt_probability = cmd.amount;
      adapter.set_faults(f);
      return cat({"ok corrupt ", num(cmd.amount)});
    case FaultKind::kTruncate:
      f.truncate_probability = cmd.amount;
      adapter.set_faults(f);
      return cat({"ok truncate ", num(cmd.amount)});
    case FaultKind::kDelay:
      f.delay_ns = static_cast<std::int64_t>(std::llround(cmd.amount * 1e6));
      adapter.set_faults(f);
      return cat({"ok delay ", num(cmd.amount), " ms"});
    case FaultKind::kClear:
      adapter.set_faults(SlcanFaults{});
      for (std::size_t i = 0; i < net.size(); ++i) {
        net.drive(i).set_heartbeat_stopped(false);
        net.drive(i).set_silent(false);
      }
      return "ok clear";
    case FaultKind::kStatus:
      return status_line(net, adapter);
    case FaultKind::kException:
    case FaultKind::kDisconnect:
      return cat({"error: ", cmd.kind == FaultKind::kException ? "exception" : "disconnect",
                  " is a Modbus fault (--protocol modbus)"});
    default:
      break;
  }
  Cia402Drive* d = net.by_node(cmd.node);
  if (d == nullptr) return cat({"error: no drive with node id ", std::to_string(cmd.node)});
  const std::string node = std::to_string(cmd.node);
  FrameList& out = net.output();
  std::string reply;
  switch (cmd.kind) {
    case FaultKind::kHeartbeatStop:
      d->set_heartbeat_stopped(true);
      reply = cat({"ok heartbeat-stop ", node});
      break;
    case FaultKind::kHeartbeatStart:
      d->set_heartbeat_stopped(false);
      reply = cat({"ok heartbeat-start ", node});
      break;
    case FaultKind::kSilent:
      d->set_silent(true);
      reply = cat({"ok silent ", node});
      break;
    case FaultKind::kAnswer:
      d->set_silent(false);
      reply = cat({"ok answer ", node});
      break;
    case FaultKind::kEmcy:
      d->raise_emcy(static_cast<std::uint16_t>(cmd.code), out);
      reply = cat({"ok emcy ", node, " ", hex16(cmd.code)});
      break;
    case FaultKind::kDriveFault:
      d->trip(static_cast<std::uint16_t>(cmd.code), net.plant(), out);
      reply = cat({"ok drive-fault ", node, " ", hex16(cmd.code)});
      break;
    default:
      reply = "error: unhandled command";
      break;
  }
  (void)now_ns;
  return reply;
}

}  // namespace sonoservo::host::sim_drives
