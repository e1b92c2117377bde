#include "can/io/make_transport.hpp"

#include <cerrno>
#include <cstdio>
#include <utility>

#include "can/candump_format.hpp"
#include "can/io/candump_log_transport.hpp"
#include "can/io/gs_usb_transport.hpp"
#include "can/io/slcan_transport.hpp"
#include "can/io/socketcan_transport.hpp"
#include "can/slcan_codec.hpp"
#include "sonoservo/protocol_io/errno_text.hpp"

namespace sonoservo::can {

std::unique_ptr<CanTransport> make_transport(std::string_view spec, std::uint32_t bitrate_bps,
                                             std::string& error) {
  const auto parsed = parse_transport_spec(spec, error);
  if (!parsed) return nullptr;
  return make_transport(*parsed, bitrate_bps, error);
}

std::unique_ptr<CanTransport> make_transport(const TransportSpec& spec, std::uint32_t bitrate_bps,
                                             std::string& error) {
  if (bitrate_bps == 0) {
    error = to_string(spec) + ": bit rate must be positive";
    return nullptr;
  }
  switch (spec.kind) {
    case TransportKind::kSlcan:
      if (!slcan::bitrate_code(bitrate_bps)) {
        error = to_string(spec) + ": " + std::to_string(bitrate_bps) +
                " bit/s is not an SLCAN rate (10k, 20k, 50k, 100k, 125k, 250k, 500k, 800k, 1M)";
        return nullptr;
      }
      return std::make_unique<SlcanTransport>(spec.device, bitrate_bps, spec.line_baud);
    case TransportKind::kSocketcan:
      // The bit rate belongs to the interface (ip link set … bitrate …), not to the socket.
      return std::make_unique<SocketcanTransport>(spec.device);
    case TransportKind::kGsUsb:
      return std::make_unique<GsUsbTransport>(spec, bitrate_bps);
  }
  error = "unknown transport kind";
  return nullptr;
}

std::unique_ptr<CanTransport> with_candump_log(std::unique_ptr<CanTransport> inner,
                                               std::string log_path, std::string& error,
                                               std::string interface) {
  if (!inner) {
    error = "candump log " + log_path + ": no transport to log";
    return nullptr;
  }
  if (interface.empty()) {
    const std::string& name = inner->name();
    constexpr std::string_view kSocketcan = "socketcan:";
    interface = name.rfind(kSocketcan, 0) == 0 ? name.substr(kSocketcan.size()) : "can0";
  }
  if (interface.size() > candump::kMaxInterface) {
    error = "candump log " + log_path + ": interface name '" + interface +
            "' is longer than 15 characters";
    return nullptr;
  }
  std::FILE* probe = std::fopen(log_path.c_str(), "w");
  if (probe == nullptr) {
    error = "candump log " + log_path + ": cannot open: " + protocol_io::errno_text(errno);
    return nullptr;
  }
  std::fclose(probe);
  return std::make_unique<CandumpLogTransport>(std::move(inner), std::move(log_path),
                                               std::move(interface));
}

}  // namespace sonoservo::can
