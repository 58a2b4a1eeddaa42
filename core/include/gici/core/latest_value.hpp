// Single-writer, multi-reader hand-over of the latest value of a trivially
// copyable struct (a sequence lock).
//
// The writer never blocks and never waits for a reader: it makes the sequence
// odd, stores the value and makes the sequence even again. A reader copies the
// value between two loads of the sequence and keeps the copy only when both
// loads saw the same even number; otherwise the copy was torn by a concurrent
// write and the reader tries again, up to a bound it chooses, counting every
// torn copy.
//
// The value is stored in std::atomic 64-bit words, so no byte of it is ever
// accessed by two threads without atomics: ThreadSanitizer-clean, unlike a
// seqlock that memcpy's plain storage. No fences (GCC's TSan does not model
// them): the writer stores the words with release after making the sequence
// odd, the reader loads them with acquire before loading the sequence again.
// A reader that sees a word of write n therefore sees the odd sequence of
// write n on its second load (the release store of the word carries it),
// and a reader whose first load saw the even sequence after write n sees at
// least the words of write n. Nothing allocates.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "gici/core/spsc_ring.hpp"  // kCacheLineBytes

namespace gici {

template <typename T>
class LatestValue {
  static_assert(std::is_trivially_copyable_v<T>, "LatestValue needs a trivially copyable type");

 public:
  LatestValue() noexcept {
    for (auto& w : words_)
      w.store(0, std::memory_order_relaxed);
  }
  LatestValue(const LatestValue&) = delete;
  LatestValue& operator=(const LatestValue&) = delete;

  // Writer side (one thread). Never blocks.
  void publish(const T& value) noexcept {
    std::array<std::uint64_t, kWords> tmp{};
    std::memcpy(tmp.data(), &value, sizeof(T));
    const std::uint64_t s = sequence_.load(std::memory_order_relaxed);
    sequence_.store(s + 1, std::memory_order_relaxed);
    for (std::size_t i = 0; i < kWords; ++i)
      words_[i].store(tmp[i], std::memory_order_release);
    sequence_.store(s + 2, std::memory_order_release);
  }

  // Reader side (any number of threads). Copies the newest value into *out
  // and returns true; false when nothing was published yet or every one of
  // 1 + max_retries copies was torn (*out is then untouched). Torn copies are
  // added to the counter.
  bool try_read(T* out, int max_retries = 8) const noexcept {
    for (int attempt = 0; attempt <= max_retries; ++attempt) {
      const std::uint64_t s1 = sequence_.load(std::memory_order_acquire);
      if (s1 == 0)
        return false;
      if ((s1 & 1U) != 0) {
        torn_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      std::array<std::uint64_t, kWords> tmp{};
      for (std::size_t i = 0; i < kWords; ++i)
        tmp[i] = words_[i].load(std::memory_order_acquire);
      const std::uint64_t s2 = sequence_.load(std::memory_order_relaxed);
      if (s1 == s2) {
        std::memcpy(static_cast<void*>(out), tmp.data(), sizeof(T));
        return true;
      }
      torn_.fetch_add(1, std::memory_order_relaxed);
    }
    return false;
  }

  // Number of values published so far.
  [[nodiscard]] std::uint64_t versions() const noexcept {
    return sequence_.load(std::memory_order_acquire) / 2;
  }
  // Copies found torn by all readers together.
  [[nodiscard]] std::uint64_t torn_reads() const noexcept {
    return torn_.load(std::memory_order_relaxed);
  }

 private:
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;
  alignas(kCacheLineBytes) std::atomic<std::uint64_t> sequence_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_;
  alignas(kCacheLineBytes) mutable std::atomic<std::uint64_t> torn_{0};
};

}  // namespace gici
