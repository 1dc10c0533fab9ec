// Seqlock and triple buffer under real threads (run under TSan, label threads): a reader never
// sees a torn value and eventually sees the last one.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "ctr/haptics/channels.h"

using namespace ctr::haptics;

namespace {
struct Big {
  std::uint64_t stamp = 0;
  std::array<std::uint64_t, 40> words{};
};
bool consistent(const Big& b) {
  for (auto w : b.words) {
    if (w != b.stamp * 2654435761u) return false;
  }
  return true;
}
}  // namespace

TEST(Seqlock, NoTornReads) {
  Seqlock<Big> s;
  std::atomic<bool> done{false};
  constexpr std::uint64_t kWrites = 20000;
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= kWrites; ++i) {
      Big b;
      b.stamp = i;
      b.words.fill(i * 2654435761u);
      s.store(b);
    }
    done.store(true);
  });
  std::uint64_t last = 0, reads = 0;
  while (!done.load() || last < kWrites) {
    const Big b = s.load();
    ASSERT_TRUE(consistent(b)) << "torn read at stamp " << b.stamp;
    ASSERT_GE(b.stamp, last);
    last = b.stamp;
    ++reads;
  }
  writer.join();
  EXPECT_EQ(last, kWrites);
  EXPECT_GT(reads, 0u);
}

TEST(TripleBuffer, NoTornReadsAndNewestWins) {
  auto tb = std::make_unique<TripleBuffer<Big>>();
  std::atomic<bool> done{false};
  constexpr std::uint64_t kWrites = 20000;
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= kWrites; ++i) {
      Big& b = tb->back();
      b.stamp = i;
      b.words.fill(i * 2654435761u);
      tb->publish();
    }
    done.store(true);
  });
  std::uint64_t last = 0;
  for (;;) {
    const bool finished = done.load();
    if (tb->update()) {
      const Big& b = tb->front();
      ASSERT_TRUE(consistent(b)) << "torn read at stamp " << b.stamp;
      ASSERT_GT(b.stamp, last);
      last = b.stamp;
    }
    if (finished && !tb->update()) break;
  }
  writer.join();
  if (tb->update()) last = tb->front().stamp;
  EXPECT_EQ(last, kWrites);
}

TEST(HapticChannels, SetPointAndIkRoundTrip) {
  auto ch = std::make_unique<HapticChannels>();
  SetPointSnapshot sp;
  sp.tick = 7;
  sp.p_W = {1, 2, 3};
  ch->set_point.store(sp);
  EXPECT_EQ(ch->set_point.load().p_W[2], 3);
  IkSnapshot ik;
  ik.seq = 9;
  ik.q_opt[15] = 0.5;
  ch->ik.store(ik);
  IkSnapshot got;
  ASSERT_TRUE(ch->ik.tryLoad(got));
  EXPECT_EQ(got.q_opt[15], 0.5);
  EXPECT_EQ(ch->ik.version(), 2u);  // the constructor's and ours
}
