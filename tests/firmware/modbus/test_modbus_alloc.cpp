// The controller side of ModbusBus allocates nothing: begin_cycle, read, write, end_cycle,
// enable, disable, enabled, fault_bits and fault_message are counted over a run that includes
// enabling, commands, and a fault with its message (the worker thread may allocate; it is not
// counted). Not built with sanitizers (they interpose the allocator themselves).
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "modbus_rig.hpp"

namespace sonoservo::fw::modbus_test {
namespace {

TEST(ModbusBusAlloc, ControllerSideAllocatesNothing) {
  Rig rig;
  ASSERT_TRUE(rig.init());
  rig.run(20);
  std::size_t message_chars = 0;
  test::alloc_count_start();
  rig.bus->enable();
  for (int k = 0; k < 300; ++k) {
    rig.cmd[0].position = rig.fb[0].position + 0.001;
    rig.cycle();
    if (k == 150) rig.sim->inject(host::ModbusSimFault::kException, 1, 2);
    message_chars += rig.bus->fault_message().size();
    (void)rig.bus->enabled();
    (void)rig.bus->fault_bits();
  }
  rig.bus->disable();
  rig.cycle();
  const long calls = test::alloc_count_stop();
  EXPECT_EQ(calls, 0) << "allocations on the controller side of ModbusBus";
  EXPECT_GT(message_chars, 0U);  // the fault path (message building) was exercised
}

}  // namespace
}  // namespace sonoservo::fw::modbus_test
