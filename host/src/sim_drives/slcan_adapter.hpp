// The adapter side of SLCAN: what a CANable (or any Lawicel-protocol USB-CAN adapter) does
// with the bytes the host writes to its serial port. Commands S0…S8, O, L, C, V, N, F, Z0/Z1
// answered like the adapter ("\r" ok, BEL refused); frames forwarded to the bus only while the
// channel is open (BEL when closed); frames from the bus encoded for the host. Fault injection
// on the host-bound frame lines: corruption (a flipped hex digit or inserted garbage bytes) and
// truncation with a seeded RNG, and an output delay (a queue with release times).
// Pure logic: no OS headers; time [ns] is an argument.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "can/slcan_codec.hpp"
#include "sim_drives/cia402_drive.hpp"

namespace sonoservo::host::sim_drives {

struct SlcanFaults {
  double corrupt_probability = 0.0;   ///< per frame line to the host
  double truncate_probability = 0.0;  ///< per frame line to the host
  std::int64_t delay_ns = 0;          ///< every byte to the host leaves this much later
};

struct SlcanAdapterCounters {
  std::uint64_t commands = 0;  ///< command lines from the host
  std::uint64_t refused = 0;   ///< BEL replies
  std::uint64_t frames_to_bus = 0;
  std::uint64_t frames_to_host = 0;
  std::uint64_t frames_not_open = 0;  ///< bus frames dropped while the channel was closed
  std::uint64_t corrupted = 0;
  std::uint64_t truncated = 0;
  std::uint64_t queue_full = 0;  ///< host-bound lines dropped (delay queue full)
};

/// Small deterministic generator (splitmix64): the same seed gives the same faults.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed = 0) : state_(seed) {}
  std::uint64_t next();
  /// Uniform in [0, 1).
  double uniform();
  /// Uniform in [0, n) (n > 0).
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }

 private:
  std::uint64_t state_;
};

class SlcanAdapter {
 public:
  /// `queue_lines`: capacity of the host-bound queue (lines) that the delay needs.
  explicit SlcanAdapter(std::uint64_t seed, std::size_t queue_lines = 16384);

  /// Bytes the host wrote; frames for the bus are appended to `to_bus`.
  void on_host_bytes(std::span<const std::uint8_t> bytes, std::int64_t now_ns, FrameList& to_bus);
  /// A frame on the bus (sent by a drive): to the host if the channel is open.
  void on_bus_frame(const can::CanFrame& f, std::int64_t now_ns);
  /// Moves the host-bound bytes due by `now_ns` into `out` (whole lines); returns the count.
  std::size_t take_due(std::int64_t now_ns, std::span<std::uint8_t> out);
  /// Release time of the oldest queued line; false when the queue is empty.
  bool next_due(std::int64_t& due_ns) const;

  void set_faults(const SlcanFaults& f) { faults_ = f; }
  [[nodiscard]] const SlcanFaults& faults() const { return faults_; }
  /// Reply "z\r"/"Z\r" to each frame the host sends (Lawicel); on by default.
  void set_tx_ack(bool on) { tx_ack_ = on; }

  [[nodiscard]] bool is_open() const { return open_; }
  [[nodiscard]] std::uint32_t bitrate_bps() const { return bitrate_bps_; }
  [[nodiscard]] const SlcanAdapterCounters& counters() const { return counters_; }
  [[nodiscard]] const can::slcan::DecoderCounters& decoder_counters() const {
    return decoder_.counters();
  }

 private:
  struct Pending {
    std::int64_t due_ns = 0;
    std::uint8_t len = 0;
    std::array<char, 40> bytes{};
  };

  void on_line(const can::slcan::Line& line, FrameList& to_bus, std::int64_t now_ns);
  void on_command(const can::slcan::Line& line, std::int64_t now_ns);
  void reply(const char* text, std::int64_t now_ns);
  void queue(const char* bytes, std::size_t len, std::int64_t now_ns);
  std::size_t inject(std::array<char, 40>& line, std::size_t len);

  can::slcan::Decoder decoder_;
  SplitMix64 rng_;
  SlcanFaults faults_;
  std::vector<Pending> queue_;  ///< ring, sized at construction
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  bool open_ = false;
  bool listen_only_ = false;
  bool timestamps_ = false;
  bool tx_ack_ = true;
  std::uint32_t bitrate_bps_ = 0;
  SlcanAdapterCounters counters_;
};

}  // namespace sonoservo::host::sim_drives
