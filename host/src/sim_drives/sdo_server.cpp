#include "sim_drives/sdo_server.hpp"

#include <algorithm>

namespace sonoservo::host::sim_drives {
namespace {

// Client command specifiers (byte 0, bits 7…5).
constexpr std::uint8_t kCcsDownloadSegment = 0;
constexpr std::uint8_t kCcsInitiateDownload = 1;
constexpr std::uint8_t kCcsInitiateUpload = 2;
constexpr std::uint8_t kCcsUploadSegment = 3;
constexpr std::uint8_t kCcsAbort = 4;

std::uint16_t index_of(const can::CanFrame& f) {
  return static_cast<std::uint16_t>(f.data[1] | (f.data[2] << 8));
}

void put_mux(std::array<std::uint8_t, 8>& r, std::uint16_t index, std::uint8_t sub) {
  r[1] = static_cast<std::uint8_t>(index);
  r[2] = static_cast<std::uint8_t>(index >> 8);
  r[3] = sub;
}

}  // namespace

bool SdoServer::abort(std::uint16_t index, std::uint8_t sub, std::uint32_t code,
                      std::array<std::uint8_t, 8>& response) {
  response = {};
  response[0] = 0x80;
  put_mux(response, index, sub);
  for (std::size_t i = 0; i < 4; ++i) response[4 + i] = static_cast<std::uint8_t>(code >> (8 * i));
  state_ = State::kIdle;
  ++counters_.aborts_sent;
  return true;
}

std::uint32_t SdoServer::commit(ObjectDictionary& od, SdoWriteHook* hook, std::uint16_t index,
                                std::uint8_t sub, std::span<const std::uint8_t> data) {
  const OdEntry* e = od.find(index, sub);
  if (e != nullptr && e->writable() && data.size() == e->size && hook != nullptr) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < data.size() && i < 4; ++i) {
      v |= static_cast<std::uint32_t>(data[i]) << (8 * i);
    }
    if (const std::uint32_t rc = hook->check_write(index, sub, v); rc != 0) return rc;
  }
  const std::uint32_t rc = od.write(index, sub, data);
  if (rc == 0) {
    ++counters_.downloads;
    if (hook != nullptr) hook->written(index, sub);
  }
  return rc;
}

bool SdoServer::handle(const can::CanFrame& request, ObjectDictionary& od, SdoWriteHook* hook,
                       std::array<std::uint8_t, 8>& response) {
  if (request.len != 8 || request.rtr) return false;  // not an SDO request: ignored
  const auto ccs = static_cast<std::uint8_t>(request.data[0] >> 5);
  switch (ccs) {
    case kCcsInitiateDownload:
      return initiate_download(request, od, hook, response);
    case kCcsDownloadSegment:
      return download_segment(request, od, hook, response);
    case kCcsInitiateUpload:
      return initiate_upload(request, od, response);
    case kCcsUploadSegment:
      return upload_segment(request, response);
    case kCcsAbort:
      state_ = State::kIdle;
      ++counters_.aborts_received;
      return false;
    default:  // block transfers and anything else
      return abort(index_of(request), request.data[3], abort_code::kBadCommand, response);
  }
}

bool SdoServer::initiate_download(const can::CanFrame& r, ObjectDictionary& od, SdoWriteHook* hook,
                                  std::array<std::uint8_t, 8>& response) {
  const std::uint16_t index = index_of(r);
  const std::uint8_t sub = r.data[3];
  const bool expedited = (r.data[0] & 0x02) != 0;
  const bool size_indicated = (r.data[0] & 0x01) != 0;
  state_ = State::kIdle;  // a new initiate ends any transfer in progress
  const OdEntry* e = od.find(index, sub);
  if (e == nullptr) {
    return abort(index, sub, od.has_index(index) ? abort_code::kNoSubIndex : abort_code::kNoObject,
                 response);
  }
  if (!e->writable()) return abort(index, sub, abort_code::kReadOnly, response);
  if (expedited) {
    const std::size_t n = size_indicated ? 4U - ((r.data[0] >> 2) & 0x03U) : e->size;
    if (n != e->size) return abort(index, sub, abort_code::kLength, response);
    const std::uint32_t rc = commit(od, hook, index, sub, std::span(r.data).subspan(4, n));
    if (rc != 0) return abort(index, sub, rc, response);
    response = {};
    response[0] = 0x60;
    put_mux(response, index, sub);
    return true;
  }
  std::size_t indicated = 0;
  if (size_indicated) {
    indicated = static_cast<std::size_t>(r.data[4]) | (static_cast<std::size_t>(r.data[5]) << 8) |
                (static_cast<std::size_t>(r.data[6]) << 16) |
                (static_cast<std::size_t>(r.data[7]) << 24);
    if (indicated != e->size) return abort(index, sub, abort_code::kLength, response);
  }
  state_ = State::kDownload;
  index_ = index;
  sub_ = sub;
  toggle_ = 0;
  expected_ = indicated;
  size_ = 0;
  response = {};
  response[0] = 0x60;
  put_mux(response, index, sub);
  return true;
}

bool SdoServer::download_segment(const can::CanFrame& r, ObjectDictionary& od, SdoWriteHook* hook,
                                 std::array<std::uint8_t, 8>& response) {
  if (state_ != State::kDownload) return abort(0, 0, abort_code::kBadCommand, response);
  const auto toggle = static_cast<std::uint8_t>((r.data[0] >> 4) & 0x01);
  if (toggle != toggle_) return abort(index_, sub_, abort_code::kToggle, response);
  const std::size_t n = 7U - ((r.data[0] >> 1) & 0x07U);
  const bool last = (r.data[0] & 0x01) != 0;
  if (size_ + n > buf_.size()) return abort(index_, sub_, abort_code::kLength, response);
  std::copy_n(r.data.begin() + 1, n, buf_.begin() + static_cast<std::ptrdiff_t>(size_));
  size_ += n;
  response = {};
  response[0] = static_cast<std::uint8_t>(0x20 | (toggle_ << 4));
  toggle_ ^= 1U;
  if (!last) return true;
  state_ = State::kIdle;
  if (expected_ != 0 && size_ != expected_)
    return abort(index_, sub_, abort_code::kLength, response);
  const std::uint32_t rc = commit(od, hook, index_, sub_, std::span(buf_).first(size_));
  if (rc != 0) return abort(index_, sub_, rc, response);
  return true;
}

bool SdoServer::initiate_upload(const can::CanFrame& r, const ObjectDictionary& od,
                                std::array<std::uint8_t, 8>& response) {
  const std::uint16_t index = index_of(r);
  const std::uint8_t sub = r.data[3];
  state_ = State::kIdle;
  std::size_t n = 0;
  const std::uint32_t rc = od.read(index, sub, buf_, n);
  if (rc != 0) return abort(index, sub, rc, response);
  response = {};
  put_mux(response, index, sub);
  if (n <= 4) {
    response[0] = static_cast<std::uint8_t>(0x43 | ((4U - n) << 2));
    std::copy_n(buf_.begin(), n, response.begin() + 4);
    ++counters_.uploads;
    return true;
  }
  response[0] = 0x41;
  for (std::size_t i = 0; i < 4; ++i) response[4 + i] = static_cast<std::uint8_t>(n >> (8 * i));
  state_ = State::kUpload;
  index_ = index;
  sub_ = sub;
  toggle_ = 0;
  size_ = n;
  offset_ = 0;
  return true;
}

bool SdoServer::upload_segment(const can::CanFrame& r, std::array<std::uint8_t, 8>& response) {
  if (state_ != State::kUpload) return abort(0, 0, abort_code::kBadCommand, response);
  const auto toggle = static_cast<std::uint8_t>((r.data[0] >> 4) & 0x01);
  if (toggle != toggle_) return abort(index_, sub_, abort_code::kToggle, response);
  const std::size_t n = std::min<std::size_t>(7, size_ - offset_);
  const bool last = offset_ + n == size_;
  response = {};
  response[0] = static_cast<std::uint8_t>((static_cast<std::size_t>(toggle_) << 4U) |
                                          ((7U - n) << 1U) | (last ? 1U : 0U));
  std::copy_n(buf_.begin() + static_cast<std::ptrdiff_t>(offset_), n, response.begin() + 1);
  offset_ += n;
  toggle_ ^= 1U;
  if (last) {
    state_ = State::kIdle;
    ++counters_.uploads;
  }
  return true;
}

}  // namespace sonoservo::host::sim_drives
