// One libmodbus connection (TCP "host:port" or an RTU tty) to the drives of a board, with the
// two transactions of an I/O round (write the command block, read the status block) and the
// classification of every failure into a timeout, an exception, a disconnect or a malformed
// answer, with a one-sentence message naming the endpoint, the unit and the registers.
// Not real-time: used by the Modbus I/O worker thread and at start-up.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "board/board.hpp"
#include "bus/fixed_text.hpp"
#include "modbus/drive_register_map.hpp"

struct _modbus;  // NOLINT(bugprone-reserved-identifier): libmodbus's own name of modbus_t

namespace sonoservo::fw::modbus {

using MessageText = FixedText<160>;

enum class LinkError : std::uint8_t {
  kNone,
  kTimeout,     ///< no (complete) answer within the response timeout
  kException,   ///< the drive answered with a Modbus exception (code in last_exception())
  kDisconnect,  ///< the connection is gone (closed by the peer, reset, not connected, I/O error)
  kProtocol,    ///< a malformed answer (bad CRC, wrong transaction id, wrong length)
};

class ModbusLink {
 public:
  explicit ModbusLink(const ModbusConfig& cfg);
  ~ModbusLink();
  ModbusLink(const ModbusLink&) = delete;
  ModbusLink& operator=(const ModbusLink&) = delete;

  /// Creates the context (first call) and connects. False with `error` set
  /// ("modbus 127.0.0.1:1502: connect failed: Connection refused").
  bool open(MessageText& error);
  /// Closes the connection (the context is kept for the next open()).
  void close();
  [[nodiscard]] bool is_open() const { return open_; }

  /// Writes registers 0..6 of `unit`.
  LinkError write_command(std::uint8_t unit, const CommandRegisters& regs, MessageText& error);
  /// Reads registers 16..22 of `unit`.
  LinkError read_status(std::uint8_t unit, StatusRegisters& regs, MessageText& error);

  /// Exception code of the last kException.
  [[nodiscard]] std::uint8_t last_exception() const { return last_exception_; }
  /// "127.0.0.1:1502" or "/dev/ttyUSB0".
  [[nodiscard]] std::string_view device() const { return cfg_.device.view(); }

 private:
  LinkError classify(int err, std::uint8_t unit, std::string_view what, MessageText& error);
  void begin_message(MessageText& m, std::uint8_t unit) const;

  ModbusConfig cfg_;
  _modbus* ctx_ = nullptr;  // NOLINT(bugprone-reserved-identifier): modbus_t
  bool open_ = false;
  std::uint8_t last_exception_ = 0;
};

/// Maps an errno value of a failed libmodbus call to its class (exception codes included).
[[nodiscard]] LinkError classify_errno(int err, std::uint8_t& exception_code);

}  // namespace sonoservo::fw::modbus
