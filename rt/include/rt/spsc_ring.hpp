// SpscRing<T>: a lock-free single-producer / single-consumer ring buffer that carries records
// from the real-time thread (producer) to a non-real-time thread (consumer, e.g. LogWriter).
//
// Fixed capacity, a power of two, allocated once by the constructor (which throws
// std::invalid_argument otherwise: it runs before the loop). T must be trivially copyable, so
// a push is a plain copy. push() and pop() are wait-free, noexcept and never allocate:
//   push  fails (returns false) when the ring is full and counts the record as dropped; the
//         real-time side never blocks on a slow consumer.
//   pop   returns false when empty.
// Indices are free-running 64-bit counters (no wrap in practice); the producer publishes with a
// release store of head_, the consumer reads it with acquire (and vice versa for tail_), and each
// side caches the other's index to touch the shared cache line only when needed. Head and tail
// live on separate cache lines to avoid false sharing.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <type_traits>

namespace rt {

template <class T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing records must be trivially copyable");

 public:
  explicit SpscRing(std::size_t capacity) : capacity_(capacity), mask_(capacity - 1) {
    if (capacity < 2 || (capacity & (capacity - 1)) != 0)
      throw std::invalid_argument("SpscRing capacity must be a power of two >= 2");
    slots_ = std::make_unique<T[]>(capacity);
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer side only.
  bool push(const T& v) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ >= capacity_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ >= capacity_) {
        drops_.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
    }
    slots_[head & mask_] = v;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer side only.
  bool pop(T& out) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return false;
    }
    out = slots_[tail & mask_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  std::size_t capacity() const noexcept { return capacity_; }
  // Records dropped by push() on a full ring (readable from either thread).
  std::uint64_t drops() const noexcept { return drops_.load(std::memory_order_relaxed); }
  // Approximate fill level (exact when both sides are idle).
  std::size_t size() const noexcept {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire));
  }
  bool empty() const noexcept { return size() == 0; }

 private:
  const std::size_t capacity_;
  const std::size_t mask_;
  std::unique_ptr<T[]> slots_;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // written by the producer
  std::uint64_t tail_cache_ = 0;                    // producer's copy of tail_
  std::atomic<std::uint64_t> drops_{0};
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // written by the consumer
  std::uint64_t head_cache_ = 0;                    // consumer's copy of head_
};

}  // namespace rt
