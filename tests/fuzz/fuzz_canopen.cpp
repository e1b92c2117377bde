// libFuzzer target: arbitrary CAN frames into the CANopen master's frame handlers (TPDOs,
// heartbeats, EMCY, SDO routing) and into an SDO client in the middle of expedited and
// segmented transfers, interleaved with watchdog checks, cycle frames, power and homing
// requests. Input: one configuration byte, then records of 13 bytes:
//   op u8 | id u16 (little-endian) | len u8 (not clamped) | flags u8 (1 ext, 2 rtr, 4 error) |
//   data[8]
// op & 3: 0 master.on_frame, 1 client.on_frame, 2 time step + check + build frames,
// 3 a request chosen by op >> 2.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "board/board.hpp"
#include "can/can_transport.hpp"
#include "canopen/canopen_master.hpp"
#include "canopen/sdo_client.hpp"

namespace {

using namespace sonoservo;

class NullTransport final : public can::CanTransport {
 public:
  bool open(std::string&) override { return true; }
  void close() override {}
  bool send(const can::CanFrame& f) override { return can::valid(f); }
  std::size_t receive(std::span<can::CanFrame>) override { return 0; }
  [[nodiscard]] can::BusState state() const override { return can::BusState::kActive; }
  bool restart() override { return true; }
  [[nodiscard]] const can::TransportCounters& counters() const override { return counters_; }
  [[nodiscard]] const std::string& name() const override { return name_; }

 private:
  can::TransportCounters counters_;
  std::string name_ = "fuzz";
};

fw::Board make_board(std::uint8_t config) {
  fw::Board b;
  b.bus = fw::BusType::kCanopen;
  b.n_joints = 1 + (config & 3U);
  const fw::DriveMode modes[] = {fw::DriveMode::kPosition, fw::DriveMode::kVelocity,
                                 fw::DriveMode::kTorque};
  for (std::size_t i = 0; i < b.n_joints; ++i) {
    b.joints[i].name.assign("j");
    b.joints[i].bus_node_id = static_cast<std::uint8_t>(i + 1);
    b.joints[i].drive_mode = modes[(i + (config >> 2)) % 3];
    b.joints[i].type = (config & 0x10U) != 0 ? fw::JointType::kPrismatic : fw::JointType::kRevolute;
  }
  b.canopen.homing = (config & 0x20U) != 0 ? fw::HomingKind::kDrive : fw::HomingKind::kNone;
  b.canopen.homing_timeout_ns = 50'000'000;
  return b;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static NullTransport transport;
  const fw::Board board = make_board(data[0]);
  canopen::CanopenMaster master(board);
  for (std::size_t i = 0; i < board.n_joints; ++i) master.set_rated_torque(i, 1000 + 100 * i);
  canopen::SdoClient client(1, transport);
  master.start_watching(0);
  std::int64_t now = 0;
  std::array<can::CanFrame, fw::kMaxJoints + 1> out{};
  std::array<fw::JointFeedback, fw::kMaxJoints> fb{};
  std::array<fw::JointCommand, fw::kMaxJoints> cmd{};
  const std::array<std::uint8_t, 20> payload{1,  2,  3,  4,  5,  6,  7,  8,  9,  10,
                                             11, 12, 13, 14, 15, 16, 17, 18, 19, 20};
  for (std::size_t at = 1; at + 13 <= size; at += 13) {
    const std::uint8_t* r = data + at;
    can::CanFrame f;
    f.id = static_cast<std::uint32_t>(r[1] | (r[2] << 8));
    f.len = r[3];
    f.extended = (r[4] & 1U) != 0;
    f.rtr = (r[4] & 2U) != 0;
    f.error = (r[4] & 4U) != 0;
    for (std::size_t k = 0; k < 8; ++k) f.data[k] = r[5 + k];
    switch (r[0] & 3U) {
      case 0:
        (void)master.on_frame(f, now);
        break;
      case 1:
        if (!client.busy()) {
          // Keep a transfer running so that responses meet every client phase.
          switch ((r[0] >> 2) & 3U) {
            case 0:
              client.start_upload(0x1008, 0, now, 10'000'000);
              break;
            case 1:
              client.start_download(0x2000, 1, std::span(payload.data(), 3), now, 10'000'000);
              break;
            default:
              client.start_download(0x2000, 1, payload, now, 10'000'000);
              break;
          }
        }
        (void)client.on_frame(f, now);
        (void)client.message();
        break;
      case 2:
        now += 1'000'000 * (1 + (r[0] >> 2));
        client.poll(now);
        master.check(now, static_cast<can::BusState>(r[1] % 5), "fuzz");
        master.read(std::span(fb.data(), board.n_joints));
        for (std::size_t i = 0; i < board.n_joints; ++i) {
          cmd[i].position = static_cast<double>(static_cast<std::int8_t>(r[5 + i])) * 1e3;
          cmd[i].velocity = static_cast<double>(static_cast<std::int8_t>(r[6])) * 1e2;
          cmd[i].effort = static_cast<double>(static_cast<std::int8_t>(r[7])) * 1e4;
        }
        master.write(std::span(cmd.data(), board.n_joints));
        (void)master.build_cycle_frames(out);
        (void)master.fault_message();
        break;
      default:
        switch ((r[0] >> 2) % 5U) {
          case 0:
            master.enable();
            break;
          case 1:
            master.disable();
            break;
          case 2:
            master.quick_stop();
            break;
          case 3:
            (void)master.start_homing();
            break;
          default:
            (void)master.homing_state();
            break;
        }
        break;
    }
  }
  return 0;
}
