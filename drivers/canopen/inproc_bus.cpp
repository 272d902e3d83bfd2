#include "drivers/canopen/inproc_bus.hpp"

#include <algorithm>

namespace att::drivers::canopen {

namespace {
bool passes(const std::vector<CanFilter>& filters, const CanFrame& f) {
  if (f.error) return true;  // error frames are governed by error reporting, not filters
  if (filters.empty()) return true;
  return std::any_of(filters.begin(), filters.end(), [&](const CanFilter& flt) {
    return flt.extended == f.extended && ((f.id ^ flt.id) & flt.mask) == 0;
  });
}
}  // namespace

class InProcBus::Endpoint final : public CanTransport {
 public:
  Endpoint(std::shared_ptr<InProcBus> bus, std::string name, std::size_t cap)
      : bus_(std::move(bus)), name_(std::move(name)), cap_(cap) {}
  ~Endpoint() override { bus_->detach(this); }

  TxStatus send(const CanFrame& frame) override {
    const TxStatus s = bus_->deliver(this, frame);
    std::lock_guard<std::mutex> l(m_);
    if (s == TxStatus::kOk) {
      ++c_.tx_frames;
    } else {
      ++c_.tx_errors;
    }
    return s;
  }

  RxStatus receive(CanFrame& out, hal::Duration timeout) override {
    std::unique_lock<std::mutex> l(m_);
    if (q_.empty()) {
      if (timeout.count() <= 0) return RxStatus::kTimeout;
      if (!cv_.wait_for(l, timeout, [&] { return !q_.empty(); })) return RxStatus::kTimeout;
    }
    out = q_.front();
    q_.pop_front();
    ++c_.rx_frames;
    return RxStatus::kOk;
  }

  void set_filters(const std::vector<CanFilter>& filters) override {
    std::lock_guard<std::mutex> l(m_);
    filters_ = filters;
  }
  void set_error_reporting(bool on) override {
    std::lock_guard<std::mutex> l(m_);
    errors_on_ = on;
  }
  BusState bus_state() const override {
    std::lock_guard<std::mutex> l(m_);
    return state_;
  }
  TransportCounters counters() const override {
    std::lock_guard<std::mutex> l(m_);
    return c_;
  }
  std::string name() const override { return "inproc:" + name_; }

  // Called by the bus with the bus mutex held.
  void push(const CanFrame& f, hal::Time now) {
    {
      std::lock_guard<std::mutex> l(m_);
      if (f.error) {
        ++c_.error_frames;
        state_ = next_bus_state(state_, decode_error_frame(f));
        if (!errors_on_) return;
      } else if (!passes(filters_, f)) {
        return;
      }
      if (q_.size() >= cap_) {
        ++c_.rx_overruns;
        return;
      }
      q_.push_back(f);
      q_.back().stamp = now;
    }
    cv_.notify_one();
  }

 private:
  std::shared_ptr<InProcBus> bus_;
  std::string name_;
  std::size_t cap_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::deque<CanFrame> q_;
  std::vector<CanFilter> filters_;
  bool errors_on_ = false;
  BusState state_ = BusState::kErrorActive;
  TransportCounters c_;
};

std::shared_ptr<CanTransport> InProcBus::endpoint(const std::string& name, std::size_t queue_capacity) {
  auto ep = std::make_shared<Endpoint>(shared_from_this(), name, std::max<std::size_t>(1, queue_capacity));
  std::lock_guard<std::mutex> l(m_);
  endpoints_.push_back(ep.get());
  if (bus_off_) ep->push(make_error_frame(BusState::kBusOff), hal::Clock::now());
  return ep;
}

TxStatus InProcBus::deliver(const Endpoint* from, const CanFrame& f) {
  if (f.dlc > 8 || f.error) return TxStatus::kError;
  const hal::Time now = hal::Clock::now();
  std::lock_guard<std::mutex> l(m_);
  if (bus_off_) return TxStatus::kBusOff;
  if (drop_next_ > 0) {
    --drop_next_;
    ++dropped_;
    return TxStatus::kOk;  // lost on the wire: the sender cannot tell
  }
  if (drop_filter_ && drop_filter_(f)) {
    ++dropped_;
    return TxStatus::kOk;
  }
  CanFrame g = f;
  g.id &= f.extended ? kCanEffMask : kCanSffMask;
  for (Endpoint* ep : endpoints_) {
    if (ep != from) ep->push(g, now);
  }
  return TxStatus::kOk;
}

void InProcBus::detach(const Endpoint* ep) {
  std::lock_guard<std::mutex> l(m_);
  endpoints_.erase(std::remove(endpoints_.begin(), endpoints_.end(), ep), endpoints_.end());
}

void InProcBus::drop_next(std::size_t n) {
  std::lock_guard<std::mutex> l(m_);
  drop_next_ = n;
}

void InProcBus::set_drop_filter(std::function<bool(const CanFrame&)> f) {
  std::lock_guard<std::mutex> l(m_);
  drop_filter_ = std::move(f);
}

void InProcBus::set_bus_off(bool off) {
  std::lock_guard<std::mutex> l(m_);
  if (off == bus_off_) return;
  bus_off_ = off;
  const CanFrame e = make_error_frame(off ? BusState::kBusOff : BusState::kErrorActive);
  const hal::Time now = hal::Clock::now();
  for (Endpoint* ep : endpoints_) ep->push(e, now);
}

bool InProcBus::bus_off() const {
  std::lock_guard<std::mutex> l(m_);
  return bus_off_;
}

std::uint64_t InProcBus::frames_dropped() const {
  std::lock_guard<std::mutex> l(m_);
  return dropped_;
}

}  // namespace att::drivers::canopen
