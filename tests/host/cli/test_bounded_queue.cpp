// BoundedQueue (host/src/cli/bounded_queue.hpp): FIFO order, drop-oldest when full with a count,
// and no loss or duplication between a producer and a consumer thread.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "cli/bounded_queue.hpp"

using sonoservo::host::BoundedQueue;

TEST(BoundedQueue, KeepsOrderAndDropsTheOldestWhenFull) {
  BoundedQueue<int> q(3);
  std::vector<int> out{99};
  q.drain(out);
  EXPECT_TRUE(out.empty());
  for (int i = 1; i <= 5; ++i) q.push(i);
  EXPECT_EQ(q.dropped(), 2u);
  q.drain(out);
  EXPECT_EQ(out, (std::vector<int>{3, 4, 5}));
  q.drain(out);
  EXPECT_TRUE(out.empty());
  BoundedQueue<int> zero(0);  // treated as capacity one
  zero.push(1);
  zero.push(2);
  zero.drain(out);
  EXPECT_EQ(out, (std::vector<int>{2}));
}

TEST(BoundedQueue, EveryValueIsDeliveredOrCountedAcrossThreads) {
  constexpr int kN = 20000;
  BoundedQueue<int> q(64);
  std::thread producer([&] {
    for (int i = 0; i < kN; ++i) q.push(i);
  });
  std::vector<int> got;
  std::vector<int> batch;
  // Bounded: the producer finishes in finitely many pushes; drain until it has and the queue
  // is empty.
  bool done = false;
  for (int round = 0; round < 10'000'000 && !done; ++round) {
    q.drain(batch);
    got.insert(got.end(), batch.begin(), batch.end());
    if (batch.empty() && got.size() + q.dropped() == static_cast<std::size_t>(kN)) done = true;
  }
  producer.join();
  q.drain(batch);
  got.insert(got.end(), batch.begin(), batch.end());
  EXPECT_EQ(got.size() + q.dropped(), static_cast<std::size_t>(kN));
  for (std::size_t i = 1; i < got.size(); ++i) ASSERT_LT(got[i - 1], got[i]) << i;
}
