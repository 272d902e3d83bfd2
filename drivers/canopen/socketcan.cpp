#include "drivers/canopen/socketcan.hpp"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cstring>
#include <stdexcept>

namespace att::drivers::canopen {

namespace {
std::runtime_error sys_error(const std::string& what, int err) {
  return std::runtime_error(what + ": " + std::strerror(err));
}

// realtime - monotonic, to map SO_TIMESTAMPNS stamps onto hal::Clock.
std::int64_t realtime_minus_monotonic_ns() {
  timespec rt{}, mo{};
  clock_gettime(CLOCK_REALTIME, &rt);
  clock_gettime(CLOCK_MONOTONIC, &mo);
  return (static_cast<std::int64_t>(rt.tv_sec) - mo.tv_sec) * 1000000000LL + (rt.tv_nsec - mo.tv_nsec);
}
}  // namespace

SocketCanTransport::SocketCanTransport(const std::string& ifname) : ifname_(ifname) {
  if (ifname.empty() || ifname.size() >= IFNAMSIZ) {
    throw std::runtime_error("socketcan: invalid interface name '" + ifname + "'");
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    const int e = errno;
    throw sys_error("socketcan: cannot open a CAN_RAW socket for '" + ifname +
                        "' (does this kernel have CAN support? modprobe can can-raw)",
                    e);
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, ifname.c_str(), ifname.size() + 1);
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw sys_error("socketcan: no CAN interface '" + ifname + "'", e);
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;  // all classes; we track the bus state
  ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask);
  const int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw sys_error("socketcan: cannot bind to '" + ifname + "'", e);
  }
}

SocketCanTransport::~SocketCanTransport() {
  if (fd_ >= 0) ::close(fd_);
}

TxStatus SocketCanTransport::send(const CanFrame& f) {
  if (f.dlc > 8 || f.error) return TxStatus::kError;
  {
    std::lock_guard<std::mutex> l(m_);
    if (state_ == BusState::kBusOff) {
      ++counters_.tx_errors;
      return TxStatus::kBusOff;
    }
  }
  can_frame cf{};
  cf.can_id = f.extended ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
  if (f.rtr) cf.can_id |= CAN_RTR_FLAG;
  cf.len = f.dlc;
  std::memcpy(cf.data, f.data.data(), 8);
  const ssize_t n = ::write(fd_, &cf, sizeof cf);
  std::lock_guard<std::mutex> l(m_);
  if (n == static_cast<ssize_t>(sizeof cf)) {
    ++counters_.tx_frames;
    return TxStatus::kOk;
  }
  ++counters_.tx_errors;
  if (n < 0 && (errno == ENOBUFS || errno == EAGAIN)) return TxStatus::kBusy;
  return TxStatus::kError;
}

RxStatus SocketCanTransport::receive(CanFrame& out, hal::Duration timeout) {
  for (;;) {
    pollfd p{fd_, POLLIN, 0};
    const std::int64_t ns = timeout.count() < 0 ? 0 : static_cast<std::int64_t>(timeout.count());
    const timespec ts{static_cast<time_t>(ns / 1000000000LL), static_cast<long>(ns % 1000000000LL)};
    const int r = ::ppoll(&p, 1, &ts, nullptr);
    if (r == 0) return RxStatus::kTimeout;
    if (r < 0) {
      if (errno == EINTR) continue;
      return RxStatus::kError;
    }
    if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0) return RxStatus::kError;
    can_frame cf{};
    iovec iov{&cf, sizeof cf};
    alignas(cmsghdr) char ctrl[CMSG_SPACE(sizeof(timespec))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = ctrl;
    msg.msg_controllen = sizeof ctrl;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    const hal::Time user_now = hal::Clock::now();
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) continue;
      return RxStatus::kError;
    }
    if (n != static_cast<ssize_t>(sizeof cf)) continue;  // not a classic frame (CAN FD): ignore
    out = CanFrame{};
    out.error = (cf.can_id & CAN_ERR_FLAG) != 0;
    out.extended = (cf.can_id & CAN_EFF_FLAG) != 0;
    out.rtr = (cf.can_id & CAN_RTR_FLAG) != 0;
    out.id = out.error ? (cf.can_id & CAN_ERR_MASK) : (cf.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK));
    out.dlc = cf.len > 8 ? 8 : cf.len;
    std::memcpy(out.data.data(), cf.data, 8);
    out.stamp = user_now;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        const std::int64_t rt_ns = static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
        const hal::Time k{hal::Duration(rt_ns - realtime_minus_monotonic_ns())};
        if (k <= user_now) out.stamp = k;  // never later than "now"
      }
    }
    std::lock_guard<std::mutex> l(m_);
    if (out.error) {
      ++counters_.error_frames;
      state_ = next_bus_state(state_, decode_error_frame(out));
      if (!errors_on_) continue;
    }
    ++counters_.rx_frames;
    return RxStatus::kOk;
  }
}

void SocketCanTransport::set_filters(const std::vector<CanFilter>& filters) {
  std::vector<can_filter> kf;
  kf.reserve(filters.size());
  for (const CanFilter& f : filters) {
    can_filter k{};
    k.can_id = f.extended ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
    k.can_mask = (f.mask & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK)) | CAN_EFF_FLAG;  // IDE must match
    kf.push_back(k);
  }
  if (kf.empty()) {
    can_filter all{0, 0};
    ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, &all, sizeof all);
  } else {
    ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, kf.data(), static_cast<socklen_t>(kf.size() * sizeof(can_filter)));
  }
}

void SocketCanTransport::set_error_reporting(bool on) {
  std::lock_guard<std::mutex> l(m_);
  errors_on_ = on;
}

BusState SocketCanTransport::bus_state() const {
  std::lock_guard<std::mutex> l(m_);
  return state_;
}

TransportCounters SocketCanTransport::counters() const {
  std::lock_guard<std::mutex> l(m_);
  return counters_;
}

std::shared_ptr<CanTransport> make_socketcan(const std::string& ifname) {
  return std::make_shared<SocketCanTransport>(ifname);
}

}  // namespace att::drivers::canopen
