// The protocol library reproduces the golden vectors byte for byte.
#include <gtest/gtest.h>

#include "golden.hpp"
#include "test_random.hpp"

namespace sonoservo::test {
namespace {

TEST(Golden, LibraryReproducesVectors) {
  std::string error;
  const auto expect = load_golden(golden_path(), error);
  ASSERT_FALSE(expect.empty()) << error;
  DeterministicBytes hr(1), cr(1001);
  protocol::Endpoint host(protocol::Role::kHost, test_key(), {}, hr.source());
  protocol::Endpoint ctl(protocol::Role::kController, test_key(), {}, cr.source());
  const auto got = run_golden_conversation(host, ctl);
  ASSERT_EQ(got.size(), expect.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].name, expect[i].name);
    EXPECT_EQ(got[i].dir, expect[i].dir);
    EXPECT_EQ(to_hex(got[i].bytes), to_hex(expect[i].bytes)) << expect[i].name;
  }
}

}  // namespace
}  // namespace sonoservo::test
