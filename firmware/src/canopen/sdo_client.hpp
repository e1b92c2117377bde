// CiA 301 SDO client: one transfer at a time to one server node, expedited and segmented,
// upload (read) and download (write). Driven by on_frame() with the server's responses and by
// poll(now) for the timeout; never blocks, never allocates (fixed buffer of kMaxSdoData bytes).
// The client sends its own abort on a timeout or a protocol error. Used at start-up, before the
// loop runs; pure: time is an argument.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "bus/fixed_text.hpp"
#include "can/can_transport.hpp"

namespace sonoservo::canopen {

/// Largest SDO payload the client transfers [bytes].
inline constexpr std::size_t kMaxSdoData = 64;

enum class SdoStatus : std::uint8_t {
  kIdle,           ///< no transfer started
  kBusy,           ///< waiting for the server
  kDone,           ///< finished; an upload's data is in data()
  kAborted,        ///< the server aborted (abort_code())
  kTimeout,        ///< no answer within the timeout (the client sent abort 0x05040000)
  kProtocolError,  ///< an answer that does not fit the transfer (the client sent an abort)
  kSendFailed,     ///< the transport refused a request frame
  kTooLarge,       ///< upload larger than kMaxSdoData (the client sent abort 0x05040005)
};

class SdoClient {
 public:
  /// Client for server `node` (1 … 127), sending through `transport`.
  SdoClient(std::uint8_t node, can::CanTransport& transport) : node_(node), tx_(&transport) {}
  /// Unbound client (node 0, no transport: every request fails with kSendFailed).
  SdoClient() = default;

  /// Starts a write of `data` (1 … kMaxSdoData bytes) to index:sub; expedited up to 4 bytes,
  /// segmented above. False when a transfer is running or `data` is empty or too long.
  bool start_download(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data,
                      std::int64_t now_ns, std::int64_t timeout_ns);
  /// Starts a read of index:sub. False when a transfer is running.
  bool start_upload(std::uint16_t index, std::uint8_t sub, std::int64_t now_ns,
                    std::int64_t timeout_ns);

  /// Offers one received frame. True when it was this server's SDO response (0x580 + node),
  /// whether or not it was expected.
  bool on_frame(const can::CanFrame& f, std::int64_t now_ns);
  /// Checks the timeout (each answer restarts it).
  void poll(std::int64_t now_ns);

  [[nodiscard]] SdoStatus status() const { return status_; }
  [[nodiscard]] bool busy() const { return status_ == SdoStatus::kBusy; }
  /// Abort code of the last failed transfer (the server's or the client's own).
  [[nodiscard]] std::uint32_t abort_code() const { return abort_code_; }
  /// Bytes read by the last upload.
  [[nodiscard]] std::span<const std::uint8_t> data() const { return {data_.data(), size_}; }
  /// The upload's first up to 4 bytes, little-endian.
  [[nodiscard]] std::uint32_t data_u32() const;
  /// One sentence on the last transfer: "node 3: SDO write 0x1600:01 refused: object cannot be
  /// mapped to the PDO (0x06040041)"; "node 3: SDO read 0x1000:00 done" on success.
  [[nodiscard]] std::string_view message();
  [[nodiscard]] std::uint8_t node() const { return node_; }
  /// Responses that arrived with no transfer running or out of turn, and short frames.
  [[nodiscard]] std::uint64_t unexpected_frames() const { return unexpected_; }

 private:
  enum class Phase : std::uint8_t { kNone, kDownInit, kDownSegment, kUpInit, kUpSegment };
  bool send(const std::array<std::uint8_t, 8>& bytes);
  void fail(SdoStatus status, std::uint32_t code, bool send_abort);
  bool send_next_download_segment();
  void on_download(const can::CanFrame& f);
  void on_upload(const can::CanFrame& f);

  std::uint8_t node_ = 0;
  can::CanTransport* tx_ = nullptr;
  SdoStatus status_ = SdoStatus::kIdle;
  Phase phase_ = Phase::kNone;
  bool upload_ = false;
  std::uint16_t index_ = 0;
  std::uint8_t sub_ = 0;
  bool toggle_ = false;
  std::int64_t deadline_ns_ = 0;
  std::int64_t timeout_ns_ = 0;
  std::uint32_t abort_code_ = 0;
  std::array<std::uint8_t, kMaxSdoData> data_{};
  std::size_t size_ = 0;      ///< download: bytes to send; upload: bytes received
  std::size_t offset_ = 0;    ///< download: bytes sent so far
  std::size_t expected_ = 0;  ///< upload: size announced by the server (0: not announced)
  std::uint64_t unexpected_ = 0;
  fw::FixedText<192> message_;
};

}  // namespace sonoservo::canopen
