// Writes tests/vectors/protocol_v1.txt from the reference conversation. Run only when the
// protocol changes on purpose (a new version): the committed file is what tests compare with.
#include <cstdio>

#include "golden.hpp"
#include "test_random.hpp"

int main() {
  using namespace sonoservo;
  test::DeterministicBytes hr(1), cr(1001);
  protocol::Endpoint host(protocol::Role::kHost, test::test_key(), {}, hr.source());
  protocol::Endpoint ctl(protocol::Role::kController, test::test_key(), {}, cr.source());
  std::printf("# sonoservo protocol v1 golden vectors (docs/protocol.md).\n");
  std::printf("# key: 000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f\n");
  std::printf(
      "# nonces and session id: tests/support/test_random.cpp, host seed 1, controller seed "
      "1001\n");
  std::printf("# name direction time_ns frame_hex\n");
  for (const auto& f : test::run_golden_conversation(host, ctl)) {
    std::printf("%s %s %lld %s\n", f.name.c_str(), f.dir.c_str(), static_cast<long long>(f.time_ns),
                test::to_hex(f.bytes).c_str());
  }
  return 0;
}
