#include "sim_drives/object_dictionary.hpp"

namespace sonoservo::host::sim_drives {
namespace {

std::uint32_t load_le(const OdEntry& e) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < e.size && i < 4; ++i) {
    v |= static_cast<std::uint32_t>(e.value[i]) << (8 * i);
  }
  return v;
}

void store_le(OdEntry& e, std::uint32_t v) {
  for (std::size_t i = 0; i < e.size && i < 4; ++i) {
    e.value[i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
}

bool is_pdo_comm(std::uint16_t index, bool& tpdo, std::size_t& n) {
  if (index >= 0x1400 && index < 0x1400 + kPdoCount) {
    tpdo = false;
    n = index - 0x1400U;
    return true;
  }
  if (index >= 0x1800 && index < 0x1800 + kPdoCount) {
    tpdo = true;
    n = index - 0x1800U;
    return true;
  }
  return false;
}

bool is_pdo_map(std::uint16_t index, bool& tpdo, std::size_t& n) {
  if (index >= 0x1600 && index < 0x1600 + kPdoCount) {
    tpdo = false;
    n = index - 0x1600U;
    return true;
  }
  if (index >= 0x1A00 && index < 0x1A00 + kPdoCount) {
    tpdo = true;
    n = index - 0x1A00U;
    return true;
  }
  return false;
}

}  // namespace

bool ObjectDictionary::add(std::uint16_t index, std::uint8_t sub, std::uint8_t size, Access access,
                           bool mappable, std::uint32_t value) {
  if (count_ == kCapacity || (size != 1 && size != 2 && size != 4)) return false;
  OdEntry& e = entries_[count_++];
  e = OdEntry{};
  e.index = index;
  e.sub = sub;
  e.size = size;
  e.access = access;
  e.mappable = mappable;
  store_le(e, value);
  return true;
}

bool ObjectDictionary::add_string(std::uint16_t index, std::uint8_t sub, const char* text) {
  if (count_ == kCapacity) return false;
  OdEntry& e = entries_[count_++];
  e = OdEntry{};
  e.index = index;
  e.sub = sub;
  e.access = Access::kConst;
  std::size_t n = 0;
  while (text[n] != '\0' && n < kMaxValueBytes) {
    e.value[n] = static_cast<std::uint8_t>(text[n]);
    ++n;
  }
  e.size = static_cast<std::uint8_t>(n);
  return true;
}

const OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t sub) const {
  for (std::size_t i = 0; i < count_; ++i) {
    if (entries_[i].index == index && entries_[i].sub == sub) return &entries_[i];
  }
  return nullptr;
}

OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t sub) {
  for (std::size_t i = 0; i < count_; ++i) {
    if (entries_[i].index == index && entries_[i].sub == sub) return &entries_[i];
  }
  return nullptr;
}

bool ObjectDictionary::has_index(std::uint16_t index) const {
  for (std::size_t i = 0; i < count_; ++i) {
    if (entries_[i].index == index) return true;
  }
  return false;
}

std::uint32_t ObjectDictionary::get(std::uint16_t index, std::uint8_t sub) const {
  const OdEntry* e = find(index, sub);
  return e != nullptr ? load_le(*e) : 0U;
}

std::int32_t ObjectDictionary::get_signed(std::uint16_t index, std::uint8_t sub) const {
  const OdEntry* e = find(index, sub);
  if (e == nullptr) return 0;
  const std::uint32_t v = load_le(*e);
  if (e->size == 1) return static_cast<std::int8_t>(static_cast<std::uint8_t>(v));
  if (e->size == 2) return static_cast<std::int16_t>(static_cast<std::uint16_t>(v));
  return static_cast<std::int32_t>(v);
}

bool ObjectDictionary::set(std::uint16_t index, std::uint8_t sub, std::uint32_t value) {
  OdEntry* e = find(index, sub);
  if (e == nullptr) return false;
  store_le(*e, value);
  return true;
}

std::uint8_t ObjectDictionary::size_of(std::uint16_t index, std::uint8_t sub) const {
  const OdEntry* e = find(index, sub);
  return e != nullptr ? e->size : std::uint8_t{0};
}

std::uint32_t ObjectDictionary::read(std::uint16_t index, std::uint8_t sub,
                                     std::span<std::uint8_t, kMaxValueBytes> out,
                                     std::size_t& size) const {
  const OdEntry* e = find(index, sub);
  if (e == nullptr) return has_index(index) ? abort_code::kNoSubIndex : abort_code::kNoObject;
  if (!e->readable()) return abort_code::kWriteOnly;
  for (std::size_t i = 0; i < e->size; ++i) out[i] = e->value[i];
  size = e->size;
  return 0;
}

std::uint32_t ObjectDictionary::write(std::uint16_t index, std::uint8_t sub,
                                      std::span<const std::uint8_t> data) {
  OdEntry* e = find(index, sub);
  if (e == nullptr) return has_index(index) ? abort_code::kNoSubIndex : abort_code::kNoObject;
  if (!e->writable()) return abort_code::kReadOnly;
  if (data.size() != e->size) return abort_code::kLength;
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < data.size() && i < 4; ++i) {
    v |= static_cast<std::uint32_t>(data[i]) << (8 * i);
  }
  if (const std::uint32_t rc = check_pdo_write(*e, v); rc != 0) return rc;
  for (std::size_t i = 0; i < data.size(); ++i) e->value[i] = data[i];
  return 0;
}

std::uint32_t ObjectDictionary::check_map_entry(bool tpdo, std::uint32_t entry) const {
  if (entry == 0) return 0;
  const auto index = static_cast<std::uint16_t>(entry >> 16);
  const auto sub = static_cast<std::uint8_t>(entry >> 8);
  const auto bits = static_cast<std::uint8_t>(entry);
  const OdEntry* e = find(index, sub);
  if (e == nullptr || !e->mappable) return abort_code::kNotMappable;
  if (tpdo ? !e->readable() : !e->writable()) return abort_code::kNotMappable;
  if (bits != 8U * e->size) return abort_code::kNotMappable;
  return 0;
}

std::uint32_t ObjectDictionary::check_pdo_write(const OdEntry& e, std::uint32_t value) const {
  bool tpdo = false;
  std::size_t n = 0;
  if (is_pdo_comm(e.index, tpdo, n)) {
    if (e.sub == 1) {
      const std::uint32_t old = load_le(e);
      // A PDO that exists may change its COB-ID only by being disabled first (CiA 301).
      const bool both_valid = (old & kPdoInvalid) == 0 && (value & kPdoInvalid) == 0;
      if (both_valid && (old & 0x1FFF'FFFFU) != (value & 0x1FFF'FFFFU)) {
        return abort_code::kValueRange;
      }
    } else if (e.sub == 2) {
      const bool ok = value <= 240 || value >= 254 || (tpdo && value >= 252);
      if (!ok) return abort_code::kValueRange;
    }
    return 0;
  }
  if (!is_pdo_map(e.index, tpdo, n)) return 0;
  const bool enabled = (get(pdo_comm_index(tpdo, n), 1) & kPdoInvalid) == 0;
  if (enabled) return abort_code::kDeviceState;
  if (e.sub == 0) {
    if (value > kMaxMapEntries) return abort_code::kValueRange;
    unsigned total_bits = 0;
    for (std::uint32_t s = 1; s <= value; ++s) {
      const std::uint32_t entry = get(e.index, static_cast<std::uint8_t>(s));
      if (const std::uint32_t rc = check_map_entry(tpdo, entry); rc != 0) return rc;
      total_bits += entry & 0xFFU;
    }
    return total_bits > 64 ? abort_code::kPdoLength : 0U;
  }
  // Entries may change only while the count (sub-index 0) is 0.
  if (get(e.index, 0) != 0) return abort_code::kDeviceState;
  return check_map_entry(tpdo, value);
}

std::size_t ObjectDictionary::mapping(bool tpdo, std::size_t n,
                                      std::span<PdoMapEntry, kMaxMapEntries> out) const {
  const std::uint16_t index = pdo_map_index(tpdo, n);
  const std::uint32_t count = get(index, 0);
  std::size_t k = 0;
  for (std::uint8_t s = 1; s <= count && k < kMaxMapEntries; ++s) {
    const std::uint32_t v = get(index, s);
    out[k++] = PdoMapEntry{static_cast<std::uint16_t>(v >> 16), static_cast<std::uint8_t>(v >> 8),
                           static_cast<std::uint8_t>(v)};
  }
  return k;
}

}  // namespace sonoservo::host::sim_drives
