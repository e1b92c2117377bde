#include "canopen/cia301.hpp"

namespace sonoservo::canopen {
namespace {

struct CodeText {
  std::uint32_t code;
  std::string_view text;
};

// Emergency error codes (CiA 301 table 21 and CiA 402 additions).
constexpr std::array<CodeText, 38> kEmcyCodes{{
    {0x0000, "error reset or no error"},
    {0x1000, "generic error"},
    {0x2000, "current"},
    {0x2100, "current, device input side"},
    {0x2200, "current inside the device"},
    {0x2300, "current, device output side"},
    {0x2310, "continuous over-current"},
    {0x2320, "short circuit or earth leakage"},
    {0x2330, "earth leakage"},
    {0x2340, "short circuit"},
    {0x3000, "voltage"},
    {0x3100, "mains voltage"},
    {0x3200, "voltage inside the device"},
    {0x3210, "DC-link over-voltage"},
    {0x3220, "DC-link under-voltage"},
    {0x3300, "output voltage"},
    {0x4000, "temperature"},
    {0x4100, "ambient temperature"},
    {0x4200, "device temperature"},
    {0x4310, "drive temperature too high"},
    {0x5000, "device hardware"},
    {0x6000, "device software"},
    {0x6100, "internal software"},
    {0x6200, "user software"},
    {0x6300, "data set"},
    {0x7000, "additional modules"},
    {0x7300, "sensor"},
    {0x7305, "incremental sensor 1 fault"},
    {0x8000, "monitoring"},
    {0x8100, "communication"},
    {0x8110, "CAN overrun (objects lost)"},
    {0x8120, "CAN in error passive mode"},
    {0x8130, "life guard error or heartbeat error"},
    {0x8140, "recovered from bus off"},
    {0x8150, "CAN-ID collision"},
    {0x8210, "PDO not processed due to length error"},
    {0x8611, "following error"},
    {0xFF00, "manufacturer-specific"},
}};

// Error code classes (the high byte, or the high nibble for the coarse classes).
constexpr std::array<CodeText, 13> kEmcyClasses{{
    {0x10, "generic error"},
    {0x20, "current"},
    {0x30, "voltage"},
    {0x40, "temperature"},
    {0x50, "device hardware"},
    {0x60, "device software"},
    {0x70, "additional modules"},
    {0x80, "monitoring"},
    {0x90, "external error"},
    {0xF0, "additional functions"},
    {0xFF, "device-specific"},
    {0x81, "communication"},
    {0x86, "control (following/position) monitoring"},
}};

// SDO abort codes (CiA 301 table 22).
constexpr std::array<CodeText, 31> kAbortCodes{{
    {0x0503'0000, "toggle bit not alternated"},
    {0x0504'0000, "SDO protocol timed out"},
    {0x0504'0001, "client/server command specifier not valid or unknown"},
    {0x0504'0002, "invalid block size"},
    {0x0504'0003, "invalid sequence number"},
    {0x0504'0004, "CRC error"},
    {0x0504'0005, "out of memory"},
    {0x0601'0000, "unsupported access to an object"},
    {0x0601'0001, "attempt to read a write-only object"},
    {0x0601'0002, "attempt to write a read-only object"},
    {0x0602'0000, "object does not exist in the object dictionary"},
    {0x0604'0041, "object cannot be mapped to the PDO"},
    {0x0604'0042, "number and length of the objects to be mapped would exceed the PDO length"},
    {0x0604'0043, "general parameter incompatibility"},
    {0x0604'0047, "general internal incompatibility in the device"},
    {0x0606'0000, "access failed due to a hardware error"},
    {0x0607'0010, "data type does not match, length of service parameter does not match"},
    {0x0607'0012, "data type does not match, length of service parameter too high"},
    {0x0607'0013, "data type does not match, length of service parameter too low"},
    {0x0609'0011, "sub-index does not exist"},
    {0x0609'0030, "invalid value for parameter (value range exceeded)"},
    {0x0609'0031, "value of parameter written too high"},
    {0x0609'0032, "value of parameter written too low"},
    {0x0609'0036, "maximum value is less than minimum value"},
    {0x060A'0023, "resource not available: SDO connection"},
    {0x0800'0000, "general error"},
    {0x0800'0020, "data cannot be transferred or stored to the application"},
    {0x0800'0021,
     "data cannot be transferred or stored to the application because of local control"},
    {0x0800'0022,
     "data cannot be transferred or stored to the application because of the present device "
     "state"},
    {0x0800'0023, "object dictionary dynamic generation fails or no object dictionary is present"},
    {0x0800'0024, "no data available"},
}};

}  // namespace

can::CanFrame nmt_frame(NmtCommand cmd, std::uint8_t node) {
  can::CanFrame f;
  f.id = kNmtId;
  f.len = 2;
  f.data[0] = static_cast<std::uint8_t>(cmd);
  f.data[1] = node;
  return f;
}

can::CanFrame sync_frame() {
  can::CanFrame f;
  f.id = kSyncId;
  f.len = 0;
  return f;
}

std::optional<std::uint8_t> decode_heartbeat(const can::CanFrame& f) {
  if (f.len != 1 || f.rtr) return std::nullopt;
  return static_cast<std::uint8_t>(f.data[0] & 0x7FU);
}

std::string_view nmt_state_name(std::uint8_t state) {
  switch (static_cast<NmtState>(state)) {
    case NmtState::kBootUp:
      return "boot-up";
    case NmtState::kStopped:
      return "stopped";
    case NmtState::kOperational:
      return "operational";
    case NmtState::kPreOperational:
      return "pre-operational";
  }
  return "unknown";
}

std::optional<Emcy> decode_emcy(const can::CanFrame& f) {
  if (f.len != 8 || f.rtr) return std::nullopt;
  Emcy e;
  e.error_code = static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8));
  e.error_register = f.data[2];
  for (std::size_t i = 0; i < e.manufacturer.size(); ++i) e.manufacturer[i] = f.data[3 + i];
  return e;
}

std::string_view emcy_description(std::uint16_t error_code) {
  for (const CodeText& c : kEmcyCodes) {
    if (c.code == error_code) return c.text;
  }
  const auto high = static_cast<std::uint32_t>(error_code >> 8);
  // Sub-classes first (0x81xx communication, 0x86xx control monitoring, 0xFFxx device).
  for (const CodeText& c : kEmcyClasses) {
    if (c.code == high) return c.text;
  }
  const std::uint32_t nibble = high & 0xF0U;
  for (const CodeText& c : kEmcyClasses) {
    if (c.code == nibble) return c.text;
  }
  return "unknown error code";
}

std::string_view error_register_name(std::uint8_t error_register) {
  constexpr std::array<std::string_view, 8> kBits{"generic",     "current",       "voltage",
                                                  "temperature", "communication", "device profile",
                                                  "reserved",    "manufacturer"};
  for (std::size_t b = 0; b < kBits.size(); ++b) {
    if (((static_cast<unsigned>(error_register) >> b) & 1U) != 0) return kBits[b];
  }
  return "none";
}

std::string_view sdo_abort_description(std::uint32_t abort_code) {
  for (const CodeText& c : kAbortCodes) {
    if (c.code == abort_code) return c.text;
  }
  return "unknown abort code";
}

}  // namespace sonoservo::canopen
