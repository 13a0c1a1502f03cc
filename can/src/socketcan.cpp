#include "can/socketcan.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

namespace can {

namespace {
std::int64_t clock_ns(clockid_t c) noexcept {
  timespec ts{};
  clock_gettime(c, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

bool socketcan_available() noexcept {
  const int s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (s < 0) return false;
  ::close(s);
  return true;
}

bool SocketCanPort::fail(const char* what) noexcept {
  errno_ = errno;
  std::snprintf(error_, sizeof error_, "%s %s: %s", what, ifname_, std::strerror(errno_));
  close();
  return false;
}

bool SocketCanPort::open(const char* ifname, const Filter* filters, int num_filters, bool error_frames) noexcept {
  close();
  std::snprintf(ifname_, sizeof ifname_, "%s", ifname);
  if (std::strlen(ifname) >= IFNAMSIZ) {
    errno = ENAMETOOLONG;
    return fail("interface name too long:");
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK, CAN_RAW);
  if (fd_ < 0) return fail("socket(PF_CAN, SOCK_RAW, CAN_RAW) for");
  const int on = 1;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0) return fail("CAN_RAW_FD_FRAMES on");
  if (filters != nullptr && num_filters > 0) {
    can_filter f[32];
    if (num_filters > 32) num_filters = 32;
    for (int i = 0; i < num_filters; ++i) f[i] = {filters[i].id, filters[i].mask | CAN_EFF_FLAG | CAN_RTR_FLAG};
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, f, sizeof(can_filter) * static_cast<unsigned>(num_filters)) != 0)
      return fail("CAN_RAW_FILTER on");
  }
  const can_err_mask_t err = error_frames ? CAN_ERR_MASK : 0;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err, sizeof err) != 0) return fail("CAN_RAW_ERR_FILTER on");
  ifreq ifr{};
  std::snprintf(ifr.ifr_name, IFNAMSIZ, "%s", ifname);
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) != 0) return fail("no CAN interface");
  const int index = ifr.ifr_ifindex;
  if (::ioctl(fd_, SIOCGIFMTU, &ifr) != 0) return fail("SIOCGIFMTU on");
  if (ifr.ifr_mtu != static_cast<int>(CANFD_MTU)) {
    errno_ = EPROTONOSUPPORT;
    std::snprintf(error_, sizeof error_, "interface %s is not CAN FD capable (MTU %d, need %d: ip link set %s mtu 72)",
                  ifname_, ifr.ifr_mtu, static_cast<int>(CANFD_MTU), ifname_);
    close();
    return false;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = index;
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) return fail("bind to");
  return true;
}

void SocketCanPort::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

PortStatus SocketCanPort::send(const Frame& f) noexcept {
  canfd_frame cf{};
  cf.can_id = f.eff ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
  if (f.rtr && !f.fd) cf.can_id |= CAN_RTR_FLAG;
  const int maxlen = f.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN;
  cf.len = static_cast<std::uint8_t>(f.len > maxlen ? maxlen : f.len);
  cf.flags = f.fd ? static_cast<std::uint8_t>(f.flags & (CANFD_BRS | CANFD_ESI)) : 0;
  std::memcpy(cf.data, f.data, cf.len);
  const std::size_t size = f.fd ? CANFD_MTU : CAN_MTU;
  const ssize_t n = ::write(fd_, &cf, size);
  if (n != static_cast<ssize_t>(size)) {
    errno_ = n < 0 ? errno : EIO;
    return PortStatus::Error;
  }
  return PortStatus::Ok;
}

PortStatus SocketCanPort::receive(Frame& f) noexcept {
  canfd_frame cf{};
  const ssize_t n = ::read(fd_, &cf, sizeof cf);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return PortStatus::Empty;
    errno_ = errno;
    return PortStatus::Error;
  }
  if (n != static_cast<ssize_t>(CANFD_MTU) && n != static_cast<ssize_t>(CAN_MTU)) {
    errno_ = EPROTO;
    return PortStatus::Error;
  }
  f = Frame{};
  f.fd = n == static_cast<ssize_t>(CANFD_MTU);
  f.error = (cf.can_id & CAN_ERR_FLAG) != 0;
  f.eff = (cf.can_id & CAN_EFF_FLAG) != 0;
  f.rtr = !f.fd && (cf.can_id & CAN_RTR_FLAG) != 0;
  f.id = f.error ? (cf.can_id & CAN_ERR_MASK) : (f.eff ? cf.can_id & CAN_EFF_MASK : cf.can_id & CAN_SFF_MASK);
  const int maxlen = f.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN;
  f.len = static_cast<std::uint8_t>(cf.len > maxlen ? maxlen : cf.len);
  f.flags = f.fd ? static_cast<std::uint8_t>(cf.flags & 0x0F) : 0;  // as candump prints them
  std::memcpy(f.data, cf.data, f.len);
  f.t_ns = clock_ns(CLOCK_REALTIME);
  return PortStatus::Ok;
}

bool SocketCanPort::wait(std::int64_t until_ns) noexcept {
  for (;;) {
    const std::int64_t left = until_ns - now_ns();
    timespec ts{};
    if (left > 0) {
      ts.tv_sec = left / 1'000'000'000;
      ts.tv_nsec = left % 1'000'000'000;
    }
    pollfd p{fd_, POLLIN, 0};
    const int r = ::ppoll(&p, 1, &ts, nullptr);
    if (r > 0) return (p.revents & POLLIN) != 0;
    if (r == 0) return false;
    if (errno != EINTR) {
      errno_ = errno;
      return false;
    }
  }
}

std::int64_t SocketCanPort::now_ns() const noexcept { return clock_ns(CLOCK_MONOTONIC); }

}  // namespace can
