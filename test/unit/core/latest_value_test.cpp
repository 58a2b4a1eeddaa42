// LatestValue (latest_value.hpp): a sequence lock over atomic words. The
// stress test runs one writer and two readers; every value the writer
// publishes is self-consistent (all words derive from one counter), so a
// torn copy that got through would be caught. Built under TSan by CI.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <thread>

#include "gici/core/alloc_counter.hpp"
#include "gici/core/latest_value.hpp"

namespace gici {
namespace {

struct Payload {
  std::uint64_t counter = 0;
  double values[20] = {};
  std::int32_t tail = 0;
};

Payload make(std::uint64_t n) {
  Payload p;
  p.counter = n;
  for (int i = 0; i < 20; ++i)
    p.values[i] = static_cast<double>(n) * 3.0 + i;
  p.tail = static_cast<std::int32_t>(n % 1000003);
  return p;
}

bool consistent(const Payload& p) {
  for (int i = 0; i < 20; ++i) {
    if (p.values[i] != static_cast<double>(p.counter) * 3.0 + i)
      return false;
  }
  return p.tail == static_cast<std::int32_t>(p.counter % 1000003);
}

TEST(LatestValue, GivenNothingPublishedThenReadFailsAndLeavesTheOutputAlone) {
  LatestValue<Payload> v;
  Payload out = make(7);
  EXPECT_FALSE(v.try_read(&out));
  EXPECT_EQ(out.counter, 7u);
  EXPECT_EQ(v.versions(), 0u);
}

TEST(LatestValue, GivenTwoPublicationsThenTheReaderSeesTheNewestWithoutAllocating) {
  LatestValue<Payload> v;
  alloc::Mark mark;
  v.publish(make(1));
  v.publish(make(2));
  Payload out;
  ASSERT_TRUE(v.try_read(&out));
  EXPECT_EQ(mark.thread_allocations(), 0u);
  EXPECT_EQ(out.counter, 2u);
  EXPECT_TRUE(consistent(out));
  EXPECT_EQ(v.versions(), 2u);
  EXPECT_EQ(v.torn_reads(), 0u);
}

TEST(LatestValue, GivenAWriterHammeringTwoReadersThenNoReadIsTornAndCountersMove) {
  LatestValue<Payload> v;
  v.publish(make(0));
  std::atomic<bool> stop{false};
  constexpr std::uint64_t kWrites = 300000;
  std::atomic<std::uint64_t> inconsistent{0};
  std::atomic<std::uint64_t> backwards{0};
  std::atomic<std::uint64_t> reads{0};
  std::atomic<std::uint64_t> failed{0};
  auto reader = [&] {
    std::uint64_t last = 0;
    while (!stop.load(std::memory_order_relaxed)) {
      Payload p;
      if (!v.try_read(&p, 4)) {
        failed.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      reads.fetch_add(1, std::memory_order_relaxed);
      if (!consistent(p))
        inconsistent.fetch_add(1, std::memory_order_relaxed);
      if (p.counter < last)
        backwards.fetch_add(1, std::memory_order_relaxed);
      last = p.counter;
    }
  };
  std::thread r1(reader), r2(reader);
  std::thread writer([&] {
    for (std::uint64_t n = 1; n <= kWrites; ++n)
      v.publish(make(n));
    stop.store(true, std::memory_order_relaxed);
  });
  writer.join();
  r1.join();
  r2.join();
  EXPECT_EQ(inconsistent.load(), 0u);
  EXPECT_EQ(backwards.load(), 0u);
  EXPECT_GT(reads.load(), 0u);
  EXPECT_EQ(v.versions(), kWrites + 1);
  Payload final_value;
  ASSERT_TRUE(v.try_read(&final_value));
  EXPECT_EQ(final_value.counter, kWrites);
  // A failed read means every one of its attempts was torn, so the torn
  // counter holds at least five per failure.
  EXPECT_GE(v.torn_reads(), failed.load() * 5);
  std::printf("%llu reads, %llu torn copies retried, %llu reads gave up\n",
              static_cast<unsigned long long>(reads.load()),
              static_cast<unsigned long long>(v.torn_reads()),
              static_cast<unsigned long long>(failed.load()));
}

}  // namespace
}  // namespace gici
