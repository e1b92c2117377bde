#include "can/transport_spec.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdio>

namespace sonoservo::can {
namespace {

/// Linux interface names: 1 … 15 characters, no '/', ':' or whitespace.
constexpr std::size_t kMaxInterfaceName = 15;

bool parse_hex16(std::string_view s, std::uint16_t& out) {
  if (s.size() != 4) return false;
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value, 16);
  if (ec != std::errc{} || end != s.data() + s.size()) return false;
  out = static_cast<std::uint16_t>(value);
  return true;
}

std::string quoted(std::string_view text) {
  return "transport spec '" + std::string(text) + "': ";
}

bool parse_slcan(std::string_view text, std::string_view rest, TransportSpec& spec,
                 std::string& error) {
  const std::size_t at = rest.rfind('@');
  std::string_view path = rest;
  if (at != std::string_view::npos) {
    path = rest.substr(0, at);
    const std::string_view baud = rest.substr(at + 1);
    std::uint32_t value = 0;
    const auto [end, ec] = std::from_chars(baud.data(), baud.data() + baud.size(), value);
    if (baud.empty() || ec != std::errc{} || end != baud.data() + baud.size() || value == 0) {
      error = quoted(text) + "bad line speed '" + std::string(baud) +
              "' (a baud rate such as 115200 or 921600)";
      return false;
    }
    spec.line_baud = value;
  }
  if (path.empty()) {
    error = quoted(text) + "slcan needs a tty path (slcan:/dev/ttyACM0[@baud])";
    return false;
  }
  spec.kind = TransportKind::kSlcan;
  spec.device = std::string(path);
  return true;
}

bool parse_socketcan(std::string_view text, std::string_view rest, TransportSpec& spec,
                     std::string& error) {
  if (rest.empty()) {
    error = quoted(text) + "socketcan needs an interface name (socketcan:can0)";
    return false;
  }
  if (rest.size() > kMaxInterfaceName) {
    error =
        quoted(text) + "interface name '" + std::string(rest) + "' is longer than 15 characters";
    return false;
  }
  for (char c : rest) {
    if (c == '/' || c == ':' || c == ' ' || c == '\t' || c == '@' || c == '#') {
      error = quoted(text) + "bad interface name '" + std::string(rest) + "'";
      return false;
    }
  }
  spec.kind = TransportKind::kSocketcan;
  spec.device = std::string(rest);
  return true;
}

/// rest after "gs_usb": "", ":vid:pid", "#serial", ":vid:pid#serial".
bool parse_gs_usb(std::string_view text, std::string_view rest, TransportSpec& spec,
                  std::string& error) {
  spec.kind = TransportKind::kGsUsb;
  const std::size_t hash = rest.find('#');
  std::string_view ids = rest.substr(0, hash);
  if (hash != std::string_view::npos) {
    spec.serial = std::string(rest.substr(hash + 1));
    if (spec.serial.empty()) {
      error = quoted(text) + "empty serial number after '#'";
      return false;
    }
  }
  if (ids.empty()) return true;
  if (ids[0] != ':') {
    error = quoted(text) + "expected gs_usb[:vid:pid][#serial]";
    return false;
  }
  ids.remove_prefix(1);
  const std::size_t colon = ids.find(':');
  if (colon == std::string_view::npos || !parse_hex16(ids.substr(0, colon), spec.vid) ||
      !parse_hex16(ids.substr(colon + 1), spec.pid)) {
    error = quoted(text) + "bad USB id '" + std::string(ids) +
            "' (four hex digits each, vid:pid such as 1d50:606f)";
    return false;
  }
  spec.has_usb_id = true;
  return true;
}

}  // namespace

std::optional<TransportSpec> parse_transport_spec(std::string_view text, std::string& error) {
  TransportSpec spec;
  const std::size_t colon = text.find(':');
  const std::size_t hash = text.find('#');
  std::string_view kind = text.substr(0, std::min(colon, hash));
  const std::string_view rest_colon =
      colon == std::string_view::npos ? std::string_view{} : text.substr(colon + 1);
  bool ok = false;
  if (kind == "slcan") {
    ok = colon != std::string_view::npos && parse_slcan(text, rest_colon, spec, error);
    if (colon == std::string_view::npos) {
      error = quoted(text) + "slcan needs a tty path (slcan:/dev/ttyACM0[@baud])";
    }
  } else if (kind == "socketcan") {
    ok = colon != std::string_view::npos && parse_socketcan(text, rest_colon, spec, error);
    if (colon == std::string_view::npos) {
      error = quoted(text) + "socketcan needs an interface name (socketcan:can0)";
    }
  } else if (kind == "gs_usb") {
    ok = parse_gs_usb(text, text.substr(kind.size()), spec, error);
  } else {
    error = quoted(text) +
            (kind.empty() ? std::string("no kind") : "unknown kind '" + std::string(kind) + "'") +
            " (slcan, socketcan, gs_usb)";
  }
  if (!ok) return std::nullopt;
  return spec;
}

std::string to_string(const TransportSpec& spec) {
  switch (spec.kind) {
    case TransportKind::kSlcan: {
      std::string s = "slcan:";
      s += spec.device;
      if (spec.line_baud != 0) {
        s += '@';
        s += std::to_string(spec.line_baud);
      }
      return s;
    }
    case TransportKind::kSocketcan:
      return "socketcan:" + spec.device;
    case TransportKind::kGsUsb: {
      std::string s = "gs_usb";
      if (spec.has_usb_id) {
        std::array<char, 16> ids{};
        std::snprintf(ids.data(), ids.size(), ":%04x:%04x", static_cast<unsigned>(spec.vid),
                      static_cast<unsigned>(spec.pid));
        s += ids.data();
      }
      if (!spec.serial.empty()) s += "#" + spec.serial;
      return s;
    }
  }
  return {};
}

}  // namespace sonoservo::can
