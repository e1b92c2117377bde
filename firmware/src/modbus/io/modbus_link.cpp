#include "modbus/io/modbus_link.hpp"

#include <modbus/modbus.h>

#include <cerrno>
#include <string>

#include "modbus/modbus_endpoint.hpp"

namespace sonoservo::fw::modbus {

namespace {

void set_timeout(modbus_t* ctx, std::int64_t ns, bool byte) {
  if (ns <= 0) ns = 1'000'000;
  const auto sec = static_cast<std::uint32_t>(ns / 1'000'000'000);
  const auto usec = static_cast<std::uint32_t>((ns % 1'000'000'000) / 1000);
  if (byte) {
    modbus_set_byte_timeout(ctx, sec, usec);
  } else {
    modbus_set_response_timeout(ctx, sec, usec);
  }
}

void append_duration(MessageText& m, std::int64_t ns) {
  if (ns % 1'000'000 == 0) {
    m.dec(ns / 1'000'000).add(" ms");
  } else {
    m.dec(ns / 1000).add(" us");
  }
}

}  // namespace

LinkError classify_errno(int err, std::uint8_t& exception_code) {
  exception_code = 0;
  if (err > MODBUS_ENOBASE && err <= EMBXGTAR) {
    exception_code = static_cast<std::uint8_t>(err - MODBUS_ENOBASE);
    return LinkError::kException;
  }
  switch (err) {
    case ETIMEDOUT:
      return LinkError::kTimeout;
    case ECONNRESET:
    case ECONNREFUSED:
    case ECONNABORTED:
    case EPIPE:
    case ENOTCONN:
    case EBADF:
    case EIO:
    case ENETDOWN:
    case ENETUNREACH:
    case EHOSTUNREACH:
    case ENXIO:
    case ENODEV:
      return LinkError::kDisconnect;
    default:
      return LinkError::kProtocol;
  }
}

ModbusLink::ModbusLink(const ModbusConfig& cfg) : cfg_(cfg) {}

ModbusLink::~ModbusLink() {
  close();
  if (ctx_ != nullptr) modbus_free(ctx_);
}

void ModbusLink::begin_message(MessageText& m, std::uint8_t unit) const {
  m.clear();
  m.add("modbus ").add(cfg_.device.view()).add(" unit ").dec(unit).add(": ");
}

bool ModbusLink::open(MessageText& error) {
  error.clear();
  if (open_) return true;
  if (ctx_ == nullptr) {
    const std::string device(cfg_.device.view());
    if (cfg_.transport == ModbusTransport::kTcp) {
      TcpEndpoint ep;
      if (!parse_tcp_endpoint(device, ep)) {
        error.add("modbus ").add(device).add(": not a TCP \"host:port\"");
        return false;
      }
      const std::string host(ep.host);
      const std::string port = std::to_string(ep.port);
      ctx_ = modbus_new_tcp_pi(host.c_str(), port.c_str());
    } else {
      ctx_ = modbus_new_rtu(device.c_str(), static_cast<int>(cfg_.baud), cfg_.parity, 8,
                            cfg_.stop_bits);
    }
    if (ctx_ == nullptr) {
      error.add("modbus ").add(device).add(": ").add(modbus_strerror(errno));
      return false;
    }
    set_timeout(ctx_, cfg_.timeout_ns, false);
    set_timeout(ctx_, cfg_.timeout_ns, true);
  }
  if (modbus_connect(ctx_) != 0) {
    const int err = errno;
    error.add("modbus ").add(cfg_.device.view()).add(": connect failed: ");
    error.add(modbus_strerror(err));
    return false;
  }
  open_ = true;
  return true;
}

void ModbusLink::close() {
  if (ctx_ != nullptr && open_) modbus_close(ctx_);
  open_ = false;
}

LinkError ModbusLink::classify(int err, std::uint8_t unit, std::string_view what,
                               MessageText& error) {
  const LinkError e = classify_errno(err, last_exception_);
  begin_message(error, unit);
  error.add(what);
  switch (e) {
    case LinkError::kTimeout:
      error.add(" timed out after ");
      append_duration(error, cfg_.timeout_ns);
      modbus_flush(ctx_);
      break;
    case LinkError::kException:
      error.add(": exception ").dec(last_exception_).add(" (");
      error.add(exception_message(last_exception_)).add(")");
      break;
    case LinkError::kDisconnect:
      error.add(": connection lost (").add(modbus_strerror(err)).add(")");
      break;
    case LinkError::kProtocol:
    case LinkError::kNone:
      error.add(": invalid answer (").add(modbus_strerror(err)).add(")");
      modbus_flush(ctx_);
      break;
  }
  return e;
}

LinkError ModbusLink::write_command(std::uint8_t unit, const CommandRegisters& regs,
                                    MessageText& error) {
  if (!open_) {
    begin_message(error, unit);
    error.add("not connected");
    return LinkError::kDisconnect;
  }
  modbus_set_slave(ctx_, unit);
  const int rc = modbus_write_registers(ctx_, kCommandStart, kCommandCount, regs.data());
  if (rc == kCommandCount) return LinkError::kNone;
  return classify(rc < 0 ? errno : EMBBADDATA, unit, "write of registers 0..6", error);
}

LinkError ModbusLink::read_status(std::uint8_t unit, StatusRegisters& regs, MessageText& error) {
  if (!open_) {
    begin_message(error, unit);
    error.add("not connected");
    return LinkError::kDisconnect;
  }
  modbus_set_slave(ctx_, unit);
  const int rc = modbus_read_registers(ctx_, kStatusStart, kStatusCount, regs.data());
  if (rc == kStatusCount) return LinkError::kNone;
  return classify(rc < 0 ? errno : EMBBADDATA, unit, "read of registers 16..22", error);
}

}  // namespace sonoservo::fw::modbus
