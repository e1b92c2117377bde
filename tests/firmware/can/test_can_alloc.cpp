// The real-time paths allocate nothing: SlcanTransport::send()/receive() over a pty, wrapped in
// the candump logger (whose writer thread may allocate: only the calling thread is counted).
// Not built with sanitizers: they interpose the allocator themselves.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <memory>
#include <string>

#include "alloc_counter.hpp"
#include "can/io/candump_log_transport.hpp"
#include "can/io/slcan_transport.hpp"
#include "fake_slcan_adapter.hpp"

namespace sonoservo::can {
namespace {

TEST(CanAlloc, SlcanSendReceiveAndLogAllocateNothing) {
  test::FakeAdapter adapter(test::AdapterMode::kAck);
  const auto path = std::filesystem::temp_directory_path() /
                    ("sonoservo_can_alloc_" + std::to_string(::getpid()) + ".log");
  CandumpLogTransport t(std::make_unique<SlcanTransport>(adapter.path(), 1'000'000), path.string());
  std::string err;
  ASSERT_TRUE(t.open(err)) << err;
  CanFrame f;
  f.id = 0x201;
  f.len = 8;
  std::array<CanFrame, 8> buf{};
  std::size_t received = 0;
  sonoservo::test::alloc_count_start();
  for (int cycle = 0; cycle < 2000; ++cycle) {
    f.data[0] = static_cast<std::uint8_t>(cycle);
    (void)t.send(f);
    if (cycle % 10 == 0) adapter.write("t1812AABB\r");
    received += t.receive(buf);
  }
  const long calls = sonoservo::test::alloc_count_stop();
  EXPECT_EQ(calls, 0);
  EXPECT_GT(received, 0U);
  EXPECT_GT(t.counters().tx_frames, 0U);
  t.close();
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace sonoservo::can
