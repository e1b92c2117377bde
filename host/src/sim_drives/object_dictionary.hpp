// The object dictionary of one simulated CiA 402 drive (CiA 301 communication objects plus the
// CiA 402 objects sonoservo's master uses): fixed capacity, values up to 32 bytes, access rights
// and PDO mappability per entry, and the checks CiA 301 puts on PDO communication and mapping
// parameters. Pure logic: no OS headers, no allocation after construction.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace sonoservo::host::sim_drives {

/// SDO abort codes (CiA 301 §7.2.4.3.17) the server sends.
namespace abort_code {
inline constexpr std::uint32_t kToggle = 0x0503'0000;       ///< toggle bit not alternated
inline constexpr std::uint32_t kTimeout = 0x0504'0000;      ///< SDO protocol timed out
inline constexpr std::uint32_t kBadCommand = 0x0504'0001;   ///< command specifier unknown
inline constexpr std::uint32_t kWriteOnly = 0x0601'0001;    ///< read of a write-only object
inline constexpr std::uint32_t kReadOnly = 0x0601'0002;     ///< write to a read-only object
inline constexpr std::uint32_t kNoObject = 0x0602'0000;     ///< object does not exist
inline constexpr std::uint32_t kNotMappable = 0x0604'0041;  ///< object cannot be mapped
inline constexpr std::uint32_t kPdoLength = 0x0604'0042;    ///< mapped objects exceed 64 bits
inline constexpr std::uint32_t kLength = 0x0607'0010;       ///< data type length mismatch
inline constexpr std::uint32_t kNoSubIndex = 0x0609'0011;   ///< sub-index does not exist
inline constexpr std::uint32_t kValueRange = 0x0609'0030;   ///< value range exceeded
inline constexpr std::uint32_t kGeneral = 0x0800'0000;      ///< general error
inline constexpr std::uint32_t kDeviceState = 0x0800'0022;  ///< not in the present state
}  // namespace abort_code

enum class Access : std::uint8_t {
  kRo,     ///< read only (changes inside the drive)
  kConst,  ///< read only, never changes
  kRw,     ///< read and write
  kWo,     ///< write only
};

/// Largest value an entry holds [bytes] (visible strings such as 1008h).
inline constexpr std::size_t kMaxValueBytes = 32;

struct OdEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t size = 0;  ///< value size [bytes]; strings: their length
  Access access = Access::kRo;
  bool mappable = false;                             ///< may appear in a PDO mapping
  std::array<std::uint8_t, kMaxValueBytes> value{};  ///< little-endian

  [[nodiscard]] bool readable() const { return access != Access::kWo; }
  [[nodiscard]] bool writable() const { return access == Access::kRw || access == Access::kWo; }
};

/// PDO mapping entry 0xIIIISSLL: index, sub-index, length [bits].
struct PdoMapEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t bits = 0;
};

/// Number of RPDOs and TPDOs each drive offers (1400h… / 1600h…, 1800h… / 1A00h…).
inline constexpr std::size_t kPdoCount = 4;
/// Entries of one PDO mapping object.
inline constexpr std::size_t kMaxMapEntries = 8;
/// PDO COB-ID bit 31: the PDO does not exist / is disabled.
inline constexpr std::uint32_t kPdoInvalid = 0x8000'0000;

class ObjectDictionary {
 public:
  static constexpr std::size_t kCapacity = 224;

  /// Adds an entry with an integer value of `size` bytes (1, 2 or 4). False when full.
  bool add(std::uint16_t index, std::uint8_t sub, std::uint8_t size, Access access, bool mappable,
           std::uint32_t value);
  /// Adds a visible-string entry (read only).
  bool add_string(std::uint16_t index, std::uint8_t sub, const char* text);

  [[nodiscard]] const OdEntry* find(std::uint16_t index, std::uint8_t sub) const;
  [[nodiscard]] OdEntry* find(std::uint16_t index, std::uint8_t sub);
  [[nodiscard]] bool has_index(std::uint16_t index) const;

  /// Raw value (zero-extended) of an integer entry; 0 when absent.
  [[nodiscard]] std::uint32_t get(std::uint16_t index, std::uint8_t sub = 0) const;
  /// Signed value, sign-extended from the entry's size.
  [[nodiscard]] std::int32_t get_signed(std::uint16_t index, std::uint8_t sub = 0) const;
  /// Sets an integer entry from inside the drive (no access check); false when absent.
  bool set(std::uint16_t index, std::uint8_t sub, std::uint32_t value);

  /// SDO read: copies the value into `out`, sets `size`; 0 or an abort code.
  std::uint32_t read(std::uint16_t index, std::uint8_t sub,
                     std::span<std::uint8_t, kMaxValueBytes> out, std::size_t& size) const;
  /// SDO write with the access, length and PDO checks; 0 or an abort code.
  std::uint32_t write(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data);

  /// Size [bytes] of an entry, or 0 when absent (the SDO server's upload size).
  [[nodiscard]] std::uint8_t size_of(std::uint16_t index, std::uint8_t sub) const;

  /// The mapping of RPDO/TPDO `n` (0-based) as the dictionary holds it; returns the count.
  std::size_t mapping(bool tpdo, std::size_t n, std::span<PdoMapEntry, kMaxMapEntries> out) const;

  [[nodiscard]] std::size_t size() const { return count_; }
  [[nodiscard]] std::span<const OdEntry> entries() const { return {entries_.data(), count_}; }

 private:
  std::uint32_t check_pdo_write(const OdEntry& e, std::uint32_t value) const;
  std::uint32_t check_map_entry(bool tpdo, std::uint32_t entry) const;

  std::array<OdEntry, kCapacity> entries_{};
  std::size_t count_ = 0;
};

/// Communication (1400h/1800h) and mapping (1600h/1A00h) index of PDO `n` (0-based).
[[nodiscard]] constexpr std::uint16_t pdo_comm_index(bool tpdo, std::size_t n) {
  return static_cast<std::uint16_t>((tpdo ? 0x1800U : 0x1400U) + n);
}
[[nodiscard]] constexpr std::uint16_t pdo_map_index(bool tpdo, std::size_t n) {
  return static_cast<std::uint16_t>((tpdo ? 0x1A00U : 0x1600U) + n);
}
/// Packs a mapping entry 0xIIIISSLL.
[[nodiscard]] constexpr std::uint32_t map_entry(std::uint16_t index, std::uint8_t sub,
                                                std::uint8_t bits) {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}

}  // namespace sonoservo::host::sim_drives
