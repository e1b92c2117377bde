// SDO server (CiA 301 §7.2.4): expedited and segmented download and upload on one object
// dictionary, toggle bit checked, aborts with the standard codes. Block transfer is not
// supported (answered with abort 0x05040001). Pure logic: one request frame in, at most one
// response frame out.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "can/can_frame.hpp"
#include "sim_drives/object_dictionary.hpp"

namespace sonoservo::host::sim_drives {

/// What the drive says about a write before and after the dictionary takes it.
class SdoWriteHook {
 public:
  virtual ~SdoWriteHook() = default;
  /// 0 to accept `value` (integer objects, ≤ 4 bytes, zero-extended), or an abort code.
  virtual std::uint32_t check_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value) = 0;
  /// Called after the dictionary stored a value written over SDO.
  virtual void written(std::uint16_t index, std::uint8_t sub) = 0;
};

struct SdoCounters {
  std::uint64_t downloads = 0;  ///< completed writes (expedited or segmented)
  std::uint64_t uploads = 0;    ///< completed reads
  std::uint64_t aborts_sent = 0;
  std::uint64_t aborts_received = 0;
};

class SdoServer {
 public:
  /// Handles one request (8 data bytes from the client, COB-ID 600h + node). Returns true with
  /// the response's 8 data bytes in `response` when one is due.
  bool handle(const can::CanFrame& request, ObjectDictionary& od, SdoWriteHook* hook,
              std::array<std::uint8_t, 8>& response);
  /// Forgets a transfer in progress (NMT reset).
  void reset() { state_ = State::kIdle; }
  [[nodiscard]] const SdoCounters& counters() const { return counters_; }
  /// True while a segmented transfer is open.
  [[nodiscard]] bool busy() const { return state_ != State::kIdle; }

 private:
  enum class State : std::uint8_t { kIdle, kDownload, kUpload };

  bool abort(std::uint16_t index, std::uint8_t sub, std::uint32_t code,
             std::array<std::uint8_t, 8>& response);
  std::uint32_t commit(ObjectDictionary& od, SdoWriteHook* hook, std::uint16_t index,
                       std::uint8_t sub, std::span<const std::uint8_t> data);
  bool initiate_download(const can::CanFrame& r, ObjectDictionary& od, SdoWriteHook* hook,
                         std::array<std::uint8_t, 8>& response);
  bool download_segment(const can::CanFrame& r, ObjectDictionary& od, SdoWriteHook* hook,
                        std::array<std::uint8_t, 8>& response);
  bool initiate_upload(const can::CanFrame& r, const ObjectDictionary& od,
                       std::array<std::uint8_t, 8>& response);
  bool upload_segment(const can::CanFrame& r, std::array<std::uint8_t, 8>& response);

  State state_ = State::kIdle;
  std::uint16_t index_ = 0;
  std::uint8_t sub_ = 0;
  std::uint8_t toggle_ = 0;
  std::size_t expected_ = 0;  ///< segmented download: indicated size (0: not indicated)
  std::size_t offset_ = 0;
  std::size_t size_ = 0;
  std::array<std::uint8_t, kMaxValueBytes> buf_{};
  SdoCounters counters_;
};

}  // namespace sonoservo::host::sim_drives
