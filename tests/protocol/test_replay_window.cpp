#include "sonoservo/protocol/replay_window.hpp"

#include <gtest/gtest.h>

namespace sonoservo::protocol {
namespace {

ReplayVerdict take(ReplayWindow& w, std::uint32_t seq) {
  const ReplayVerdict v = w.check(seq);
  if (v == ReplayVerdict::kFresh || v == ReplayVerdict::kReordered) w.accept(seq);
  return v;
}

TEST(ReplayWindow, InOrderThenDuplicate) {
  ReplayWindow w;
  for (std::uint32_t s = 1; s <= 100; ++s) EXPECT_EQ(take(w, s), ReplayVerdict::kFresh);
  EXPECT_EQ(take(w, 100), ReplayVerdict::kDuplicate);
  EXPECT_EQ(take(w, 99), ReplayVerdict::kDuplicate);
  EXPECT_EQ(w.newest(), 100U);
}

TEST(ReplayWindow, ZeroIsNeverValid) {
  ReplayWindow w;
  EXPECT_EQ(take(w, 0), ReplayVerdict::kInvalid);
}

TEST(ReplayWindow, ReorderInsideWindowAcceptedOnce) {
  ReplayWindow w;
  EXPECT_EQ(take(w, 10), ReplayVerdict::kFresh);
  EXPECT_EQ(take(w, 7), ReplayVerdict::kReordered);
  EXPECT_EQ(take(w, 7), ReplayVerdict::kDuplicate);
  EXPECT_EQ(take(w, 9), ReplayVerdict::kReordered);
  EXPECT_EQ(take(w, 11), ReplayVerdict::kFresh);
  EXPECT_EQ(take(w, 8), ReplayVerdict::kReordered);
}

TEST(ReplayWindow, WindowEdges) {
  ReplayWindow w;
  EXPECT_EQ(take(w, 1000), ReplayVerdict::kFresh);
  EXPECT_EQ(take(w, 1000 - ReplayWindow::kSize + 1), ReplayVerdict::kReordered);
  EXPECT_EQ(take(w, 1000 - ReplayWindow::kSize), ReplayVerdict::kTooOld);
  EXPECT_EQ(take(w, 1), ReplayVerdict::kTooOld);
}

TEST(ReplayWindow, LargeJumpClearsHistory) {
  ReplayWindow w;
  EXPECT_EQ(take(w, 5), ReplayVerdict::kFresh);
  EXPECT_EQ(take(w, 5 + 1000), ReplayVerdict::kFresh);
  EXPECT_EQ(take(w, 1005 - 1), ReplayVerdict::kReordered);
  EXPECT_EQ(take(w, 0xFFFFFFFFU), ReplayVerdict::kFresh);
  EXPECT_EQ(take(w, 0xFFFFFFFFU), ReplayVerdict::kDuplicate);
}

}  // namespace
}  // namespace sonoservo::protocol
