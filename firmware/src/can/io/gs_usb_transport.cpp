#include "can/io/gs_usb_transport.hpp"

#include <libusb.h>
#include <sys/time.h>

#include <cstdio>
#include <cstring>

#include "can/can_error.hpp"

namespace sonoservo::can {
namespace {

std::string usb_id_text(std::uint16_t vid, std::uint16_t pid) {
  std::array<char, 16> buf{};
  std::snprintf(buf.data(), buf.size(), "%04x:%04x", static_cast<unsigned>(vid),
                static_cast<unsigned>(pid));
  return buf.data();
}

std::string usb_error(int code) {
  return std::string(libusb_error_name(code)) + ": " + libusb_strerror(code);
}

constexpr unsigned kBulkTimeoutMs = 0;  // rx transfers wait for the bus, however long
constexpr int kInterface = 0;

}  // namespace

GsUsbTransport::GsUsbTransport(const TransportSpec& spec, std::uint32_t bitrate_bps)
    : spec_(spec), bitrate_bps_(bitrate_bps), name_(to_string(spec)) {}

GsUsbTransport::~GsUsbTransport() {
  close();
}

std::size_t GsUsbTransport::tx_in_flight() const {
  std::size_t n = 0;
  for (std::size_t i = 0; i < kTxSlots; ++i) {
    if (tx_awaiting_echo_[i] || tx_submitted_[i]) ++n;
  }
  return n;
}

bool GsUsbTransport::find_device(std::string& error) {
  std::string looked_for;
  if (spec_.has_usb_id) {
    looked_for = usb_id_text(spec_.vid, spec_.pid);
  } else {
    for (const UsbId& id : kGsUsbDefaultIds) {
      if (!looked_for.empty()) looked_for += ", ";
      looked_for += usb_id_text(id.vid, id.pid);
    }
  }
  if (!spec_.serial.empty()) looked_for += " with serial " + spec_.serial;
  const std::string not_found = "gs_usb: no gs_usb device found (looked for " + looked_for + ")";

  libusb_device** list = nullptr;
  const ssize_t count = libusb_get_device_list(ctx_, &list);
  if (count < 0) {
    error = not_found + ": cannot list USB devices (" + usb_error(static_cast<int>(count)) + ")";
    return false;
  }
  std::string open_failure;
  for (ssize_t i = 0; i < count && handle_ == nullptr; ++i) {
    libusb_device* dev = list[i];
    libusb_device_descriptor desc{};
    if (libusb_get_device_descriptor(dev, &desc) != 0) continue;
    bool match = false;
    if (spec_.has_usb_id) {
      match = desc.idVendor == spec_.vid && desc.idProduct == spec_.pid;
    } else {
      for (const UsbId& id : kGsUsbDefaultIds) {
        match = match || (desc.idVendor == id.vid && desc.idProduct == id.pid);
      }
    }
    if (!match) continue;
    const std::string where = usb_id_text(desc.idVendor, desc.idProduct) + " on bus " +
                              std::to_string(libusb_get_bus_number(dev)) + " address " +
                              std::to_string(libusb_get_device_address(dev));
    libusb_device_handle* h = nullptr;
    const int rc = libusb_open(dev, &h);
    if (rc != 0) {
      open_failure = "gs_usb: found " + where + " but cannot open it (" + usb_error(rc) +
                     (rc == LIBUSB_ERROR_ACCESS ? "; install a udev rule giving access" : "") + ")";
      continue;
    }
    std::array<unsigned char, 128> serial{};
    int n = 0;
    if (desc.iSerialNumber != 0) {
      n = libusb_get_string_descriptor_ascii(h, desc.iSerialNumber, serial.data(),
                                             static_cast<int>(serial.size() - 1));
    }
    const std::string serial_text =
        n > 0
            ? std::string(reinterpret_cast<const char*>(serial.data()), static_cast<std::size_t>(n))
            : std::string();
    if (!spec_.serial.empty() && serial_text != spec_.serial) {
      libusb_close(h);
      continue;
    }
    handle_ = h;
    name_ = "gs_usb:" + usb_id_text(desc.idVendor, desc.idProduct);
    if (!serial_text.empty()) name_ += "#" + serial_text;
  }
  libusb_free_device_list(list, 1);
  if (handle_ == nullptr) {
    error = open_failure.empty() ? not_found : open_failure;
    return false;
  }
  return true;
}

bool GsUsbTransport::control_out(gs_usb::Request req, std::uint16_t value,
                                 std::span<std::uint8_t> data, std::string& error) {
  const int rc = libusb_control_transfer(
      handle_, gs_usb::kRequestTypeOut, static_cast<std::uint8_t>(req), value, kInterface,
      data.data(), static_cast<std::uint16_t>(data.size()), kControlTimeoutMs);
  if (rc < 0 || static_cast<std::size_t>(rc) != data.size()) {
    error = name_ + ": control request " + std::to_string(static_cast<int>(req)) + " failed (" +
            (rc < 0 ? usb_error(rc) : "short transfer") + ")";
    return false;
  }
  return true;
}

bool GsUsbTransport::control_in(gs_usb::Request req, std::uint16_t value,
                                std::span<std::uint8_t> data, std::string& error) {
  const int rc = libusb_control_transfer(
      handle_, gs_usb::kRequestTypeIn, static_cast<std::uint8_t>(req), value, kInterface,
      data.data(), static_cast<std::uint16_t>(data.size()), kControlTimeoutMs);
  if (rc < 0 || static_cast<std::size_t>(rc) != data.size()) {
    error = name_ + ": control request " + std::to_string(static_cast<int>(req)) + " failed (" +
            (rc < 0 ? usb_error(rc) : "short reply") + ")";
    return false;
  }
  return true;
}

bool GsUsbTransport::configure(std::string& error) {
  (void)libusb_set_auto_detach_kernel_driver(handle_, 1);
  const int rc = libusb_claim_interface(handle_, kInterface);
  if (rc != 0) {
    error = name_ + ": cannot claim interface 0 (" + usb_error(rc) +
            (rc == LIBUSB_ERROR_BUSY ? "; another program uses the adapter" : "") + ")";
    return false;
  }
  claimed_ = true;
  auto host_format = gs_usb::encode_host_format();
  if (!control_out(gs_usb::Request::kHostFormat, 1, host_format, error)) return false;
  std::array<std::uint8_t, 12> config_bytes{};
  if (!control_in(gs_usb::Request::kDeviceConfig, 1, config_bytes, error)) return false;
  const auto config = gs_usb::decode_device_config(config_bytes);
  if (!config || spec_.channel > config->icount) {
    error = name_ + ": channel " + std::to_string(spec_.channel) +
            " does not exist (the device has " + std::to_string(config ? config->icount + 1 : 0) +
            ")";
    return false;
  }
  std::array<std::uint8_t, gs_usb::kBtConstSize> bt_bytes{};
  if (!control_in(gs_usb::Request::kBtConst, spec_.channel, bt_bytes, error)) return false;
  const auto bt = gs_usb::decode_bt_const(bt_bytes);
  std::string timing_error;
  const auto timing = bt ? gs_usb::calc_bit_timing(*bt, bitrate_bps_, timing_error)
                         : std::optional<gs_usb::BitTiming>{};
  if (!timing) {
    error = name_ + ": " + (bt ? timing_error : std::string("bad BT_CONST reply"));
    return false;
  }
  timing_ = *timing;
  auto reset = gs_usb::encode_mode(gs_usb::kModeReset, 0);
  if (!control_out(gs_usb::Request::kMode, spec_.channel, reset, error)) return false;
  auto timing_bytes = gs_usb::encode_bit_timing(timing_);
  if (!control_out(gs_usb::Request::kBitTiming, spec_.channel, timing_bytes, error)) return false;
  auto start = gs_usb::encode_mode(gs_usb::kModeStart, 0);
  if (!control_out(gs_usb::Request::kMode, spec_.channel, start, error)) return false;

  for (std::size_t i = 0; i < kRxTransfers; ++i) {
    rx_[i] = libusb_alloc_transfer(0);
    if (rx_[i] == nullptr) {
      error = name_ + ": cannot allocate USB transfers";
      return false;
    }
    libusb_fill_bulk_transfer(rx_[i], handle_, gs_usb::kEndpointIn, rx_buf_[i].data(),
                              static_cast<int>(kBufferSize), &GsUsbTransport::rx_callback, this,
                              kBulkTimeoutMs);
    const int s = libusb_submit_transfer(rx_[i]);
    if (s != 0) {
      error = name_ + ": cannot start receiving (" + usb_error(s) + ")";
      return false;
    }
    rx_busy_[i] = true;
  }
  for (std::size_t i = 0; i < kTxSlots; ++i) {
    tx_[i] = libusb_alloc_transfer(0);
    if (tx_[i] == nullptr) {
      error = name_ + ": cannot allocate USB transfers";
      return false;
    }
  }
  return true;
}

bool GsUsbTransport::open(std::string& error) {
  close();
  counters_ = {};
  const int rc = libusb_init(&ctx_);
  if (rc != 0) {
    ctx_ = nullptr;
    error = "gs_usb: no gs_usb device found: libusb cannot start (" + usb_error(rc) + ")";
    return false;
  }
  if (!find_device(error) || !configure(error)) {
    release();
    return false;
  }
  state_ = BusState::kActive;
  return true;
}

void GsUsbTransport::release() {
  state_ = BusState::kClosed;  // completions from here on are not resubmitted
  if (handle_ != nullptr && claimed_) {
    auto reset = gs_usb::encode_mode(gs_usb::kModeReset, 0);
    (void)libusb_control_transfer(handle_, gs_usb::kRequestTypeOut,
                                  static_cast<std::uint8_t>(gs_usb::Request::kMode), spec_.channel,
                                  kInterface, reset.data(), reset.size(), 100);
  }
  for (std::size_t i = 0; i < kRxTransfers; ++i) {
    if (rx_busy_[i]) (void)libusb_cancel_transfer(rx_[i]);
  }
  for (std::size_t i = 0; i < kTxSlots; ++i) {
    if (tx_submitted_[i]) (void)libusb_cancel_transfer(tx_[i]);
  }
  // Let the cancellations complete (bounded: 100 × 10 ms).
  for (int round = 0; ctx_ != nullptr && round < 100; ++round) {
    bool busy = false;
    for (bool b : rx_busy_) busy = busy || b;
    for (bool b : tx_submitted_) busy = busy || b;
    if (!busy) break;
    timeval tv{0, 10'000};
    (void)libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
  }
  for (auto& t : rx_) {
    if (t != nullptr) libusb_free_transfer(t);
    t = nullptr;
  }
  for (auto& t : tx_) {
    if (t != nullptr) libusb_free_transfer(t);
    t = nullptr;
  }
  rx_busy_ = {};
  tx_submitted_ = {};
  tx_awaiting_echo_ = {};
  ring_head_ = ring_size_ = 0;
  if (handle_ != nullptr) {
    if (claimed_) (void)libusb_release_interface(handle_, kInterface);
    libusb_close(handle_);
  }
  claimed_ = false;
  handle_ = nullptr;
  if (ctx_ != nullptr) libusb_exit(ctx_);
  ctx_ = nullptr;
}

void GsUsbTransport::close() {
  release();
  state_ = BusState::kClosed;
}

void GsUsbTransport::rx_callback(libusb_transfer* t) {
  static_cast<GsUsbTransport*>(t->user_data)->on_rx(t);
}

void GsUsbTransport::tx_callback(libusb_transfer* t) {
  static_cast<GsUsbTransport*>(t->user_data)->on_tx(t);
}

void GsUsbTransport::on_rx(libusb_transfer* t) {
  std::size_t slot = 0;
  while (slot < kRxTransfers && rx_[slot] != t) ++slot;
  if (slot == kRxTransfers) return;
  rx_busy_[slot] = false;
  if (t->status == LIBUSB_TRANSFER_NO_DEVICE) {
    state_ = BusState::kClosed;
    return;
  }
  if (t->status == LIBUSB_TRANSFER_CANCELLED) return;
  if (t->status == LIBUSB_TRANSFER_COMPLETED) {
    handle_in_packet(
        std::span<const std::uint8_t>(t->buffer, static_cast<std::size_t>(t->actual_length)));
  }
  if (state_ != BusState::kClosed && libusb_submit_transfer(t) == 0) rx_busy_[slot] = true;
}

void GsUsbTransport::handle_in_packet(std::span<const std::uint8_t> packet) {
  const auto h = gs_usb::unpack(packet, false);
  const auto f = h ? gs_usb::to_can_frame(*h) : std::optional<CanFrame>{};
  if (!f) {
    ++counters_.rx_malformed;
    return;
  }
  if (h->echo_id != gs_usb::kRxEchoId) {
    if (h->echo_id < kTxSlots) tx_awaiting_echo_[h->echo_id] = false;  // it reached the bus
    return;
  }
  if ((h->flags & gs_usb::kFrameFlagOverflow) != 0) ++counters_.rx_overflow;
  if (f->error) {
    err::apply(*f, state_, counters_);
  } else {
    ++counters_.rx_frames;
  }
  if (ring_size_ == kRxRing) {
    ++counters_.rx_overflow;
    return;
  }
  ring_[(ring_head_ + ring_size_) % kRxRing] = *f;
  ++ring_size_;
}

void GsUsbTransport::on_tx(libusb_transfer* t) {
  std::size_t slot = 0;
  while (slot < kTxSlots && tx_[slot] != t) ++slot;
  if (slot == kTxSlots) return;
  tx_submitted_[slot] = false;
  if (t->status == LIBUSB_TRANSFER_NO_DEVICE) state_ = BusState::kClosed;
  if (t->status != LIBUSB_TRANSFER_COMPLETED) {
    tx_awaiting_echo_[slot] = false;  // never reached the device
    if (t->status != LIBUSB_TRANSFER_CANCELLED) ++counters_.tx_dropped;
  }
}

void GsUsbTransport::pump() {
  if (ctx_ == nullptr) return;
  timeval zero{0, 0};
  (void)libusb_handle_events_timeout_completed(ctx_, &zero, nullptr);
}

bool GsUsbTransport::send(const CanFrame& frame) {
  pump();
  if (state_ == BusState::kClosed || handle_ == nullptr || !valid(frame) || frame.error) {
    ++counters_.tx_dropped;
    return false;
  }
  std::size_t slot = 0;
  while (slot < kTxSlots && (tx_submitted_[slot] || tx_awaiting_echo_[slot])) ++slot;
  if (slot == kTxSlots) {
    ++counters_.tx_dropped;  // the device has not echoed the last kTxSlots frames yet
    return false;
  }
  const gs_usb::HostFrame h =
      gs_usb::to_host_frame(frame, static_cast<std::uint32_t>(slot), spec_.channel);
  const std::size_t n = gs_usb::pack(h, tx_buf_[slot]);
  libusb_fill_bulk_transfer(tx_[slot], handle_, gs_usb::kEndpointOut, tx_buf_[slot].data(),
                            static_cast<int>(n), &GsUsbTransport::tx_callback, this, 1000);
  const int rc = libusb_submit_transfer(tx_[slot]);
  if (rc != 0) {
    if (rc == LIBUSB_ERROR_NO_DEVICE) state_ = BusState::kClosed;
    ++counters_.tx_dropped;
    return false;
  }
  tx_submitted_[slot] = true;
  tx_awaiting_echo_[slot] = true;
  ++counters_.tx_frames;
  return true;
}

std::size_t GsUsbTransport::receive(std::span<CanFrame> out) {
  pump();
  std::size_t count = 0;
  while (count < out.size() && ring_size_ > 0) {
    out[count++] = ring_[ring_head_];
    ring_head_ = (ring_head_ + 1) % kRxRing;
    --ring_size_;
  }
  return count;
}

bool GsUsbTransport::restart() {
  std::string ignored;
  const TransportCounters kept = counters_;
  const bool ok = open(ignored);
  counters_ = kept;
  return ok;
}

}  // namespace sonoservo::can
