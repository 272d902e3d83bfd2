#pragma once
// Thread-edge primitives of the daemon. One named primitive per edge, each with a
// declared overflow policy and counters (docs/architecture.md lists every edge).
//
//  * SampleQueue<T>: bounded, lock-free, single-producer single-consumer hand-off of
//    large samples (scans, images) without allocation once configured. A pool of
//    `depth` preallocated slots circulates through two boost::lockfree::spsc_queue of
//    slot indices: `free_` (consumer -> producer) and `filled_` (producer -> consumer).
//    The producer writes a sample straight into a slot (the driver's read() fills it),
//    so nothing is copied. Overflow policies:
//      - kDropNewest: the producer finds no free slot; it reads into a scratch slot
//        that is then discarded and counted in `dropped` (the consumer keeps the
//        oldest, in order).
//      - kSkipToLatest: the consumer drains the queue and gets only the newest sample;
//        the older ones go back to the pool and count as `skipped` (for the gesture and
//        verification paths, which only care about "now"). The producer side still drops
//        the newest if the consumer holds every slot.
//  * Doorbell: an eventfd the producers ring after publishing and a consumer waits on
//    (with a timeout), so one consumer can wait for several queues. ring() is one
//    non-blocking write(2): no lock, no allocation.
//  * LatestBox<T>: triple buffer, one writer and one reader, latest value wins; neither
//    side ever waits. State that several threads read gets one box per reader.
//  * EventRing<T>: trivially copyable records (events) through a bounded spsc_queue,
//    drop-newest when full, counted.
//
// Thread safety: exactly one producer thread and one consumer thread per queue; the
// counters are atomics readable from any thread.
#include <sys/eventfd.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "hal/time.hpp"

namespace att::daemon {

enum class OverflowPolicy { kDropNewest, kSkipToLatest };
inline const char* to_string(OverflowPolicy p) {
  return p == OverflowPolicy::kDropNewest ? "drop-newest" : "skip-to-latest";
}

/// Counters every edge exposes for `status`.
struct QueueCounters {
  std::uint64_t pushed = 0;   ///< samples the producer published
  std::uint64_t dropped = 0;  ///< lost at the producer (no free slot / ring full)
  std::uint64_t skipped = 0;  ///< discarded by a skip-to-latest consumer
  std::uint64_t popped = 0;   ///< handed to the consumer
};

class Doorbell {
 public:
  Doorbell() : fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
    if (fd_ < 0) throw std::runtime_error("eventfd failed");
  }
  ~Doorbell() { ::close(fd_); }
  Doorbell(const Doorbell&) = delete;
  Doorbell& operator=(const Doorbell&) = delete;
  /// Producer side: real-time safe (one non-blocking write).
  void ring() {
    const std::uint64_t one = 1;
    [[maybe_unused]] auto n = ::write(fd_, &one, sizeof one);
  }
  /// Consumer side: true if rung (the ring count is reset), false on timeout.
  bool wait(hal::Duration timeout) {
    pollfd p{fd_, POLLIN, 0};
    const int ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count());
    if (::poll(&p, 1, ms < 0 ? 0 : ms) <= 0) return false;
    std::uint64_t v = 0;
    [[maybe_unused]] auto n = ::read(fd_, &v, sizeof v);
    return true;
  }
  int fd() const { return fd_; }

 private:
  int fd_;
};

template <class T>
class SampleQueue {
 public:
  /// depth slots, each initialised by `init` (reserve buffers to their maximum size
  /// here: that is what keeps the running path allocation-free).
  SampleQueue(std::string name, std::size_t depth, OverflowPolicy policy, const std::function<void(T&)>& init = {},
              Doorbell* bell = nullptr)
      : name_(std::move(name)), policy_(policy), depth_(depth), slots_(depth + 1), published_at_(depth + 1),
        free_(depth), filled_(depth), bell_(bell) {
    if (depth == 0) throw std::invalid_argument("SampleQueue depth must be > 0");
    for (auto& s : slots_) {
      if (init) init(s);
    }
    for (std::uint32_t i = 0; i < depth; ++i) free_.push(i);
  }
  SampleQueue(const SampleQueue&) = delete;
  SampleQueue& operator=(const SampleQueue&) = delete;

  // ---- producer thread ----
  /// The slot to fill next (the same one until publish()). Never null: when the pool is
  /// exhausted it is a scratch slot whose sample publish() drops.
  T& acquire() {
    if (cur_ == kNone) {
      std::uint32_t i = 0;
      cur_ = free_.pop(i) ? i : scratch();
    }
    return slots_[cur_];
  }
  /// Hands the acquired slot to the consumer (or drops it, see policy). Returns false
  /// if the sample was dropped.
  bool publish() {
    if (cur_ == kNone) return false;
    const std::uint32_t i = cur_;
    cur_ = kNone;
    if (i == scratch()) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    published_at_[i] = hal::Clock::now();
    filled_.push(i);  // cannot fail: at most depth indices exist
    pushed_.fetch_add(1, std::memory_order_relaxed);
    if (bell_) bell_->ring();
    return true;
  }

  // ---- consumer thread ----
  /// Next sample in order (kDropNewest) or the newest one (kSkipToLatest), or nullptr.
  /// The pointer stays valid until release().
  T* pop() {
    std::uint32_t i = 0;
    if (!filled_.pop(i)) return nullptr;
    if (policy_ == OverflowPolicy::kSkipToLatest) {
      std::uint32_t j = 0;
      while (filled_.pop(j)) {
        free_.push(i);
        skipped_.fetch_add(1, std::memory_order_relaxed);
        i = j;
      }
    }
    held_ = i;
    popped_.fetch_add(1, std::memory_order_relaxed);
    return &slots_[i];
  }
  /// When the sample handed out by the last pop() was published (hand-off latency).
  hal::Time published_at() const { return published_at_[held_]; }
  /// Returns the slot from the last pop() to the pool.
  void release() {
    if (held_ == kNone) return;
    free_.push(held_);
    held_ = kNone;
  }

  // ---- any thread ----
  QueueCounters counters() const {
    return {pushed_.load(std::memory_order_relaxed), dropped_.load(std::memory_order_relaxed),
            skipped_.load(std::memory_order_relaxed), popped_.load(std::memory_order_relaxed)};
  }
  const std::string& name() const { return name_; }
  OverflowPolicy policy() const { return policy_; }
  std::size_t depth() const { return depth_; }

 private:
  static constexpr std::uint32_t kNone = 0xffffffffu;
  std::uint32_t scratch() const { return static_cast<std::uint32_t>(depth_); }

  std::string name_;
  OverflowPolicy policy_;
  std::size_t depth_;
  std::vector<T> slots_;  // depth_ pool slots + 1 scratch (producer only)
  std::vector<hal::Time> published_at_;
  boost::lockfree::spsc_queue<std::uint32_t> free_;
  boost::lockfree::spsc_queue<std::uint32_t> filled_;
  Doorbell* bell_;
  std::uint32_t cur_ = kNone;   // producer's acquired slot
  std::uint32_t held_ = kNone;  // consumer's popped slot
  std::atomic<std::uint64_t> pushed_{0}, dropped_{0}, skipped_{0}, popped_{0};
};

/// Triple buffer: one writer, one reader, latest value wins, wait-free both sides.
template <class T>
class LatestBox {
 public:
  explicit LatestBox(const T& initial = T{}) : buf_{initial, initial, initial} {}
  LatestBox(const LatestBox&) = delete;
  LatestBox& operator=(const LatestBox&) = delete;

  // writer: fill write_buffer() then publish(), or write(v).
  T& write_buffer() { return buf_[back_]; }
  void publish() {
    const std::uint8_t old = middle_.exchange(static_cast<std::uint8_t>(back_ | kDirty), std::memory_order_acq_rel);
    back_ = old & kIndex;
    writes_.fetch_add(1, std::memory_order_relaxed);
  }
  void write(const T& v) {
    write_buffer() = v;
    publish();
  }

  // reader: update() then read(); update() says whether something new arrived.
  bool update() {
    if (!(middle_.load(std::memory_order_acquire) & kDirty)) return false;
    const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = old & kIndex;
    return true;
  }
  const T& read() const { return buf_[front_]; }
  /// update() + read() for the common case.
  const T& latest() {
    update();
    return read();
  }
  std::uint64_t writes() const { return writes_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::uint8_t kDirty = 0x4;
  static constexpr std::uint8_t kIndex = 0x3;
  T buf_[3];
  std::uint8_t back_ = 0;   // writer's
  std::uint8_t front_ = 2;  // reader's
  std::atomic<std::uint8_t> middle_{1};
  std::atomic<std::uint64_t> writes_{0};
};

/// Bounded SPSC ring of small trivially copyable records, drop-newest when full.
template <class T>
class EventRing {
  static_assert(std::is_trivially_copyable_v<T>, "EventRing holds trivially copyable records");

 public:
  explicit EventRing(std::size_t capacity, Doorbell* bell = nullptr) : q_(capacity), bell_(bell) {}
  bool push(const T& e) {
    if (!q_.push(e)) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    pushed_.fetch_add(1, std::memory_order_relaxed);
    if (bell_) bell_->ring();
    return true;
  }
  bool pop(T& e) { return q_.pop(e); }
  QueueCounters counters() const {
    return {pushed_.load(std::memory_order_relaxed), dropped_.load(std::memory_order_relaxed), 0, 0};
  }

 private:
  boost::lockfree::spsc_queue<T> q_;
  Doorbell* bell_;
  std::atomic<std::uint64_t> pushed_{0}, dropped_{0};
};

}  // namespace att::daemon

#include <mutex>
#include <optional>

namespace att::daemon {

/// Hand-over of bulky, rarely changing values (parameters, target maps) from a
/// non-real-time thread to a real-time one. post() locks; take() never blocks: it only
/// try_locks, so a real-time reader skips a beat rather than waiting.
template <class T>
class Mailbox {
 public:
  void post(T v) {
    std::lock_guard<std::mutex> l(m_);
    v_ = std::move(v);
    has_.store(true, std::memory_order_release);
  }
  bool take(T& out) {
    if (!has_.load(std::memory_order_acquire)) return false;
    std::unique_lock<std::mutex> l(m_, std::try_to_lock);
    if (!l.owns_lock() || !v_) return false;
    out = std::move(*v_);
    v_.reset();
    has_.store(false, std::memory_order_relaxed);
    return true;
  }

 private:
  std::mutex m_;
  std::optional<T> v_;
  std::atomic<bool> has_{false};
};

}  // namespace att::daemon
