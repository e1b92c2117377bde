// CANopen (CiA 301) predefined connection set: function codes and COB-IDs of the 11-bit
// identifiers, NMT command specifiers and the heartbeat states. Facts of the standard; pure.
#pragma once

#include <cstdint>

namespace sonoservo::canopen {

inline constexpr std::uint32_t kNmtId = 0x000;      ///< NMT node control (master → nodes)
inline constexpr std::uint32_t kSyncId = 0x080;     ///< SYNC
inline constexpr std::uint32_t kEmcyBase = 0x080;   ///< + node id: EMCY
inline constexpr std::uint32_t kTpdo1Base = 0x180;  ///< + node id (drive → master)
inline constexpr std::uint32_t kRpdo1Base = 0x200;  ///< + node id (master → drive)
inline constexpr std::uint32_t kTpdo2Base = 0x280;
inline constexpr std::uint32_t kRpdo2Base = 0x300;
inline constexpr std::uint32_t kTpdo3Base = 0x380;
inline constexpr std::uint32_t kRpdo3Base = 0x400;
inline constexpr std::uint32_t kTpdo4Base = 0x480;
inline constexpr std::uint32_t kRpdo4Base = 0x500;
inline constexpr std::uint32_t kSdoTxBase = 0x580;      ///< + node id: SDO server → client
inline constexpr std::uint32_t kSdoRxBase = 0x600;      ///< + node id: SDO client → server
inline constexpr std::uint32_t kHeartbeatBase = 0x700;  ///< + node id: heartbeat / boot-up

inline constexpr std::uint8_t kMinNodeId = 1;
inline constexpr std::uint8_t kMaxNodeId = 127;

/// NMT command specifiers (byte 0 of an NMT frame; byte 1 is the node id, 0 = all).
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

/// NMT state in a heartbeat (byte 0, bit 7 is the toggle of node guarding and is masked off).
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};

/// Function code (the top 4 bits of an 11-bit COB-ID) and the node id (the low 7 bits).
[[nodiscard]] constexpr std::uint32_t function_code(std::uint32_t cob_id) {
  return cob_id & 0x780;
}
[[nodiscard]] constexpr std::uint8_t node_of(std::uint32_t cob_id) {
  return static_cast<std::uint8_t>(cob_id & 0x7F);
}

}  // namespace sonoservo::canopen
