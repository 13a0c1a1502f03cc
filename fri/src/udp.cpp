// UdpSocket: thin RAII wrapper over the POSIX socket calls; rules in fri/udp.hpp.
#include "fri/udp.hpp"

#include <errno.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "enum_names.hpp"

namespace fri {

UdpSocket& UdpSocket::operator=(UdpSocket&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = o.fd_;
    error_ = o.error_;
    o.fd_ = -1;
  }
  return *this;
}

bool UdpSocket::open(const char* host, std::uint16_t port) noexcept {
  close();
  Peer local;
  if (!Peer::parse(host ? host : "0.0.0.0", port, local)) {
    error_ = EINVAL;
    return false;
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    error_ = errno;
    return false;
  }
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local.addr), sizeof local.addr) != 0) {
    error_ = errno;
    close();
    return false;
  }
  return true;
}

void UdpSocket::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool UdpSocket::local(Peer& out) const noexcept {
  socklen_t n = sizeof out.addr;
  return fd_ >= 0 && ::getsockname(fd_, reinterpret_cast<sockaddr*>(&out.addr), &n) == 0;
}

SocketStatus UdpSocket::send_to(std::span<const std::uint8_t> data, const Peer& to) noexcept {
  for (;;) {
    const ssize_t n = ::sendto(fd_, data.data(), data.size(), MSG_DONTWAIT,
                               reinterpret_cast<const sockaddr*>(&to.addr), sizeof to.addr);
    if (n >= 0) return static_cast<std::size_t>(n) == data.size() ? SocketStatus::Ok : SocketStatus::Error;
    if (errno == EINTR) continue;
    error_ = errno;
    return errno == EAGAIN || errno == EWOULDBLOCK ? SocketStatus::WouldBlock : SocketStatus::Error;
  }
}

SocketStatus UdpSocket::recv_from(std::span<std::uint8_t> buf, std::size_t& len, Peer& from) noexcept {
  len = 0;
  for (;;) {
    socklen_t alen = sizeof from.addr;
    // MSG_TRUNC: the return value is the real datagram length even if it did not fit.
    const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), MSG_DONTWAIT | MSG_TRUNC,
                                 reinterpret_cast<sockaddr*>(&from.addr), &alen);
    if (n >= 0) {
      if (static_cast<std::size_t>(n) > buf.size()) {
        len = buf.size();
        return SocketStatus::Truncated;
      }
      len = static_cast<std::size_t>(n);
      return SocketStatus::Ok;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return SocketStatus::WouldBlock;
    error_ = errno;
    return SocketStatus::Error;
  }
}

SocketStatus UdpSocket::wait_readable(std::chrono::nanoseconds timeout) noexcept {
  pollfd p{fd_, POLLIN, 0};
  const auto ns = timeout.count() < 0 ? 0 : timeout.count();
  const timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
  const int r = ::ppoll(&p, 1, &ts, nullptr);
  if (r > 0) return (p.revents & POLLIN) ? SocketStatus::Ok : SocketStatus::Error;
  if (r == 0 || errno == EINTR) return SocketStatus::WouldBlock;
  error_ = errno;
  return SocketStatus::Error;
}

namespace {
constexpr const char* kSocketStatusNames[] = {"Ok", "WouldBlock", "Error", "Truncated"};
}  // namespace

const char* to_string(SocketStatus s) noexcept { return detail::enum_name(s, kSocketStatusNames); }

}  // namespace fri
