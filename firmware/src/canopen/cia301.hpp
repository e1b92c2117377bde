// CiA 301 communication objects the master produces and consumes: NMT node control, SYNC,
// heartbeat / boot-up, EMCY, with English descriptions of the common emergency error codes and
// SDO abort codes. Pure: no OS headers, no allocation.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "can/can_frame.hpp"
#include "canopen/cob_id.hpp"

namespace sonoservo::canopen {

/// NMT node control frame (COB-ID 0): `cmd` to `node` (0: all nodes).
[[nodiscard]] can::CanFrame nmt_frame(NmtCommand cmd, std::uint8_t node);
/// SYNC without counter (COB-ID 0x80, no data).
[[nodiscard]] can::CanFrame sync_frame();

/// Heartbeat / boot-up payload: the NMT state (toggle bit masked off); nullopt when the frame is
/// not one byte long.
[[nodiscard]] std::optional<std::uint8_t> decode_heartbeat(const can::CanFrame& f);
/// "boot-up", "stopped", "operational", "pre-operational" or "unknown".
[[nodiscard]] std::string_view nmt_state_name(std::uint8_t state);

/// One emergency message (EMCY, 8 bytes).
struct Emcy {
  std::uint16_t error_code = 0;                ///< CiA 301 / 402 error code (0x0000: error reset)
  std::uint8_t error_register = 0;             ///< object 1001h
  std::array<std::uint8_t, 5> manufacturer{};  ///< manufacturer-specific bytes 3 … 7
};
/// Decodes an EMCY frame; nullopt unless it is 8 bytes long.
[[nodiscard]] std::optional<Emcy> decode_emcy(const can::CanFrame& f);
/// English description of an error code: the exact entry when listed, else its class
/// ("current", "voltage", …, "manufacturer-specific").
[[nodiscard]] std::string_view emcy_description(std::uint16_t error_code);
/// Name of the lowest set bit of an error register ("generic", "current", "voltage",
/// "temperature", "communication", "device profile", "manufacturer"), "none" when zero.
[[nodiscard]] std::string_view error_register_name(std::uint8_t error_register);

/// English description of an SDO abort code ("object cannot be mapped to the PDO");
/// "unknown abort code" when not listed.
[[nodiscard]] std::string_view sdo_abort_description(std::uint32_t abort_code);

/// SDO abort codes the client itself sends.
inline constexpr std::uint32_t kAbortToggle = 0x0503'0000;
inline constexpr std::uint32_t kAbortTimeout = 0x0504'0000;
inline constexpr std::uint32_t kAbortCommand = 0x0504'0001;
inline constexpr std::uint32_t kAbortOutOfMemory = 0x0504'0005;
inline constexpr std::uint32_t kAbortGeneral = 0x0800'0000;

}  // namespace sonoservo::canopen
