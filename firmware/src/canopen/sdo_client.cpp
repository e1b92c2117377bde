#include "canopen/sdo_client.hpp"

#include "canopen/cia301.hpp"
#include "canopen/cob_id.hpp"
#include "sonoservo/protocol/wire.hpp"

namespace sonoservo::canopen {
namespace {

// Command specifiers (byte 0, bits 7-5).
constexpr std::uint8_t kCcsDownloadSegment = 0x00;
constexpr std::uint8_t kCcsDownloadInit = 0x20;
constexpr std::uint8_t kCcsUploadInit = 0x40;
constexpr std::uint8_t kCcsUploadSegment = 0x60;
constexpr std::uint8_t kCsAbort = 0x80;
constexpr std::uint8_t kScsUploadSegment = 0x00;
constexpr std::uint8_t kScsDownloadSegment = 0x20;
constexpr std::uint8_t kScsUploadInit = 0x40;
constexpr std::uint8_t kScsDownloadInit = 0x60;

void put_mux(std::array<std::uint8_t, 8>& b, std::uint16_t index, std::uint8_t sub) {
  b[1] = static_cast<std::uint8_t>(index & 0xFFU);
  b[2] = static_cast<std::uint8_t>(index >> 8);
  b[3] = sub;
}

}  // namespace

bool SdoClient::send(const std::array<std::uint8_t, 8>& bytes) {
  can::CanFrame f;
  f.id = kSdoRxBase + node_;
  f.len = 8;
  f.data = bytes;
  return tx_ != nullptr && tx_->send(f);
}

void SdoClient::fail(SdoStatus status, std::uint32_t code, bool send_abort) {
  abort_code_ = code;
  status_ = status;
  phase_ = Phase::kNone;
  if (send_abort) {
    std::array<std::uint8_t, 8> b{};
    b[0] = kCsAbort;
    put_mux(b, index_, sub_);
    for (std::size_t i = 0; i < 4; ++i) b[4 + i] = static_cast<std::uint8_t>(code >> (8 * i));
    (void)send(b);
  }
}

bool SdoClient::start_download(std::uint16_t index, std::uint8_t sub,
                               std::span<const std::uint8_t> data, std::int64_t now_ns,
                               std::int64_t timeout_ns) {
  if (busy() || data.empty() || data.size() > kMaxSdoData) return false;
  index_ = index;
  sub_ = sub;
  upload_ = false;
  abort_code_ = 0;
  size_ = data.size();
  offset_ = 0;
  for (std::size_t i = 0; i < data.size(); ++i) data_[i] = data[i];
  timeout_ns_ = timeout_ns;
  deadline_ns_ = now_ns + timeout_ns;
  toggle_ = false;
  status_ = SdoStatus::kBusy;
  std::array<std::uint8_t, 8> b{};
  put_mux(b, index, sub);
  if (size_ <= 4) {
    // Expedited, size indicated: n = 4 − size unused bytes in bits 3-2, e = 1, s = 1.
    b[0] = static_cast<std::uint8_t>(kCcsDownloadInit | ((4U - size_) << 2) | 0x03U);
    for (std::size_t i = 0; i < size_; ++i) b[4 + i] = data_[i];
  } else {
    // Segmented, size indicated in bytes 4-7.
    b[0] = kCcsDownloadInit | 0x01U;
    for (std::size_t i = 0; i < 4; ++i) b[4 + i] = static_cast<std::uint8_t>(size_ >> (8 * i));
  }
  phase_ = Phase::kDownInit;
  if (!send(b)) {
    fail(SdoStatus::kSendFailed, 0, false);
    return true;
  }
  return true;
}

bool SdoClient::start_upload(std::uint16_t index, std::uint8_t sub, std::int64_t now_ns,
                             std::int64_t timeout_ns) {
  if (busy()) return false;
  index_ = index;
  sub_ = sub;
  upload_ = true;
  abort_code_ = 0;
  size_ = 0;
  expected_ = 0;
  timeout_ns_ = timeout_ns;
  deadline_ns_ = now_ns + timeout_ns;
  toggle_ = false;
  status_ = SdoStatus::kBusy;
  phase_ = Phase::kUpInit;
  std::array<std::uint8_t, 8> b{};
  b[0] = kCcsUploadInit;
  put_mux(b, index, sub);
  if (!send(b)) fail(SdoStatus::kSendFailed, 0, false);
  return true;
}

bool SdoClient::send_next_download_segment() {
  const std::size_t left = size_ - offset_;
  const std::size_t n = left < 7 ? left : 7;
  const bool last = offset_ + n == size_;
  std::array<std::uint8_t, 8> b{};
  b[0] = static_cast<std::uint8_t>(kCcsDownloadSegment | (toggle_ ? 0x10U : 0U) | ((7U - n) << 1) |
                                   (last ? 1U : 0U));
  for (std::size_t i = 0; i < n; ++i) b[1 + i] = data_[offset_ + i];
  offset_ += n;
  return send(b);
}

bool SdoClient::on_frame(const can::CanFrame& f, std::int64_t now_ns) {
  if (f.extended || f.rtr || f.error || f.id != kSdoTxBase + node_) return false;
  if (!busy() || f.len != 8) {
    ++unexpected_;
    return true;
  }
  const std::uint8_t cs = f.data[0] & 0xE0U;
  if (cs == kCsAbort) {
    // Index/sub of the abort are not checked: one transfer at a time, so it is ours.
    fail(SdoStatus::kAborted, protocol::load_u32(f.data.data() + 4), false);
    return true;
  }
  deadline_ns_ = now_ns + timeout_ns_;
  if (upload_) {
    on_upload(f);
  } else {
    on_download(f);
  }
  return true;
}

void SdoClient::on_download(const can::CanFrame& f) {
  const std::uint8_t cs = f.data[0] & 0xE0U;
  if (phase_ == Phase::kDownInit) {
    if (cs != kScsDownloadInit) return fail(SdoStatus::kProtocolError, kAbortCommand, true);
    const auto index = static_cast<std::uint16_t>(f.data[1] | (f.data[2] << 8));
    if (index != index_ || f.data[3] != sub_) {
      return fail(SdoStatus::kProtocolError, kAbortGeneral, true);
    }
    if (size_ <= 4) {
      status_ = SdoStatus::kDone;
      phase_ = Phase::kNone;
      return;
    }
    phase_ = Phase::kDownSegment;
    if (!send_next_download_segment()) fail(SdoStatus::kSendFailed, 0, false);
    return;
  }
  if (phase_ != Phase::kDownSegment || cs != kScsDownloadSegment) {
    return fail(SdoStatus::kProtocolError, kAbortCommand, true);
  }
  const bool t = (f.data[0] & 0x10U) != 0;
  if (t != toggle_) return fail(SdoStatus::kProtocolError, kAbortToggle, true);
  toggle_ = !toggle_;
  if (offset_ == size_) {
    status_ = SdoStatus::kDone;
    phase_ = Phase::kNone;
    return;
  }
  if (!send_next_download_segment()) fail(SdoStatus::kSendFailed, 0, false);
}

void SdoClient::on_upload(const can::CanFrame& f) {
  const std::uint8_t cs = f.data[0] & 0xE0U;
  if (phase_ == Phase::kUpInit) {
    if (cs != kScsUploadInit) return fail(SdoStatus::kProtocolError, kAbortCommand, true);
    const auto index = static_cast<std::uint16_t>(f.data[1] | (f.data[2] << 8));
    if (index != index_ || f.data[3] != sub_) {
      return fail(SdoStatus::kProtocolError, kAbortGeneral, true);
    }
    const bool expedited = (f.data[0] & 0x02U) != 0;
    const bool sized = (f.data[0] & 0x01U) != 0;
    if (expedited) {
      // Size indicated: 4 − n bytes; not indicated: all four (CiA 301 leaves it open).
      size_ = sized ? 4U - ((f.data[0] >> 2) & 0x03U) : 4U;
      for (std::size_t i = 0; i < size_; ++i) data_[i] = f.data[4 + i];
      status_ = SdoStatus::kDone;
      phase_ = Phase::kNone;
      return;
    }
    expected_ = sized ? protocol::load_u32(f.data.data() + 4) : 0;
    if (expected_ > kMaxSdoData) return fail(SdoStatus::kTooLarge, kAbortOutOfMemory, true);
    phase_ = Phase::kUpSegment;
    std::array<std::uint8_t, 8> b{};
    b[0] = kCcsUploadSegment;
    if (!send(b)) fail(SdoStatus::kSendFailed, 0, false);
    return;
  }
  if (phase_ != Phase::kUpSegment || cs != kScsUploadSegment) {
    return fail(SdoStatus::kProtocolError, kAbortCommand, true);
  }
  const bool t = (f.data[0] & 0x10U) != 0;
  if (t != toggle_) return fail(SdoStatus::kProtocolError, kAbortToggle, true);
  const std::size_t n = 7U - ((f.data[0] >> 1) & 0x07U);
  if (size_ + n > kMaxSdoData) return fail(SdoStatus::kTooLarge, kAbortOutOfMemory, true);
  for (std::size_t i = 0; i < n; ++i) data_[size_ + i] = f.data[1 + i];
  size_ += n;
  const bool last = (f.data[0] & 0x01U) != 0;
  if (last) {
    if (expected_ != 0 && size_ != expected_) {
      return fail(SdoStatus::kProtocolError, kAbortGeneral, true);
    }
    status_ = SdoStatus::kDone;
    phase_ = Phase::kNone;
    return;
  }
  toggle_ = !toggle_;
  std::array<std::uint8_t, 8> b{};
  b[0] = static_cast<std::uint8_t>(kCcsUploadSegment | (toggle_ ? 0x10U : 0U));
  if (!send(b)) fail(SdoStatus::kSendFailed, 0, false);
}

void SdoClient::poll(std::int64_t now_ns) {
  if (busy() && now_ns >= deadline_ns_) fail(SdoStatus::kTimeout, kAbortTimeout, true);
}

std::uint32_t SdoClient::data_u32() const {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < size_ && i < 4; ++i)
    v |= static_cast<std::uint32_t>(data_[i]) << (8 * i);
  return v;
}

std::string_view SdoClient::message() {
  message_.clear();
  message_.add("node ").udec(node_).add(": SDO ").add(upload_ ? "read " : "write ");
  message_.hex(index_, 4).add(':').hex_digits(sub_, 2);
  switch (status_) {
    case SdoStatus::kIdle:
      message_.add(" not started");
      break;
    case SdoStatus::kBusy:
      message_.add(" in progress");
      break;
    case SdoStatus::kDone:
      message_.add(" done");
      break;
    case SdoStatus::kAborted:
      message_.add(" refused: ").add(sdo_abort_description(abort_code_)).add(" (");
      message_.hex(abort_code_, 8).add(')');
      break;
    case SdoStatus::kTimeout:
      message_.add(" timed out after ").dec(timeout_ns_ / 1'000'000).add(" ms (no answer)");
      break;
    case SdoStatus::kProtocolError:
      message_.add(" failed: unexpected answer, aborted with ");
      message_.add(sdo_abort_description(abort_code_)).add(" (").hex(abort_code_, 8).add(')');
      break;
    case SdoStatus::kSendFailed:
      message_.add(" failed: the CAN transport refused the request");
      break;
    case SdoStatus::kTooLarge:
      message_.add(" failed: more than ").udec(kMaxSdoData).add(" bytes");
      break;
  }
  return message_.view();
}

}  // namespace sonoservo::canopen
