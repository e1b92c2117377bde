#include "can/io/socketcan_transport.hpp"

#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "can/can_error.hpp"
#include "sonoservo/protocol_io/errno_text.hpp"

namespace sonoservo::can {

can_frame to_kernel_frame(const CanFrame& f) {
  can_frame k{};
  if (f.error) {
    k.can_id = CAN_ERR_FLAG | (f.id & CAN_ERR_MASK);
  } else if (f.extended) {
    k.can_id = CAN_EFF_FLAG | (f.id & CAN_EFF_MASK);
  } else {
    k.can_id = f.id & CAN_SFF_MASK;
  }
  if (f.rtr && !f.error) k.can_id |= CAN_RTR_FLAG;
  k.len = f.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : f.len;
  if (!f.rtr) std::memcpy(k.data, f.data.data(), k.len);
  return k;
}

CanFrame from_kernel_frame(const can_frame& k) {
  CanFrame f;
  f.error = (k.can_id & CAN_ERR_FLAG) != 0;
  if (f.error) {
    f.id = k.can_id & CAN_ERR_MASK;
  } else {
    f.extended = (k.can_id & CAN_EFF_FLAG) != 0;
    f.rtr = (k.can_id & CAN_RTR_FLAG) != 0;
    f.id = k.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  }
  f.len = k.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : k.len;
  if (!f.rtr) std::memcpy(f.data.data(), k.data, f.len);
  return f;
}

SocketcanTransport::SocketcanTransport(std::string interface)
    : interface_(std::move(interface)), name_("socketcan:" + interface_) {}

SocketcanTransport::~SocketcanTransport() {
  close();
}

void SocketcanTransport::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  state_ = BusState::kClosed;
}

bool SocketcanTransport::open(std::string& error) {
  close();
  counters_ = {};
  return open_socket(error);
}

bool SocketcanTransport::open_socket(std::string& error) {
  if (interface_.empty() || interface_.size() >= IFNAMSIZ) {
    error = name_ + ": bad interface name";
    return false;
  }
  // The interface first (works without kernel CAN support), then the CAN socket.
  const unsigned index = ::if_nametoindex(interface_.c_str());
  if (index == 0) {
    error = name_ + ": no such CAN interface (" + protocol_io::errno_text(errno) +
            "; see ip -details link show, or for a test bus: ip link add dev " + interface_ +
            " type vcan)";
    return false;
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    error = name_ + ": cannot create a CAN socket (" + protocol_io::errno_text(errno) +
            "; is the can-raw module loaded?)";
    return false;
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface_.c_str(), interface_.size());
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) {
    error = name_ + ": no such CAN interface (" + protocol_io::errno_text(errno) + ")";
    close();
    return false;
  }
  ifreq hw{};
  std::memcpy(hw.ifr_name, interface_.c_str(), interface_.size());
  if (::ioctl(fd_, SIOCGIFHWADDR, &hw) == 0 && hw.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    error = name_ + ": " + interface_ + " is not a CAN interface";
    close();
    return false;
  }
  ifreq flags{};
  std::memcpy(flags.ifr_name, interface_.c_str(), interface_.size());
  if (::ioctl(fd_, SIOCGIFFLAGS, &flags) == 0 && (flags.ifr_flags & IFF_UP) == 0) {
    error = name_ + ": " + interface_ + " is down (ip link set " + interface_ +
            " up type can bitrate 1000000 restart-ms 100)";
    close();
    return false;
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) {
    error = name_ + ": cannot receive error frames (" + protocol_io::errno_text(errno) + ")";
    close();
    return false;
  }
  const int one = 1;
  (void)::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one);  // kernel drop count
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    error = name_ + ": cannot bind to " + interface_ + " (" + protocol_io::errno_text(errno) + ")";
    close();
    return false;
  }
  kernel_drops_ = 0;
  state_ = BusState::kActive;
  return true;
}

bool SocketcanTransport::send(const CanFrame& frame) {
  if (fd_ < 0 || !valid(frame) || frame.error) {
    ++counters_.tx_dropped;
    return false;
  }
  const can_frame k = to_kernel_frame(frame);
  const ssize_t n = ::send(fd_, &k, sizeof k, MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof k)) {
    ++counters_.tx_frames;
    return true;
  }
  ++counters_.tx_dropped;  // ENOBUFS / EAGAIN: the interface's tx queue is full
  if (n < 0 && (errno == ENETDOWN || errno == ENODEV || errno == ENXIO)) {
    ::close(fd_);
    fd_ = -1;
    state_ = BusState::kClosed;
  }
  return false;
}

void SocketcanTransport::on_error_frame(const CanFrame& f) {
  err::apply(f, state_, counters_);
}

std::size_t SocketcanTransport::receive(std::span<CanFrame> out) {
  std::size_t count = 0;
  while (fd_ >= 0 && count < out.size()) {
    can_frame k{};
    iovec iov{&k, sizeof k};
    alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(std::uint32_t))> control{};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control.data();
    msg.msg_controllen = control.size();
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN) {  // ENETDOWN, ENODEV: the interface went down or away
        ::close(fd_);
        fd_ = -1;
        state_ = BusState::kClosed;
      }
      break;
    }
    if (n != static_cast<ssize_t>(sizeof k)) {
      ++counters_.rx_malformed;
      continue;
    }
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
        counters_.rx_overflow += drops - kernel_drops_;
        kernel_drops_ = drops;
      }
    }
    const CanFrame f = from_kernel_frame(k);
    if (f.error) {
      on_error_frame(f);
    } else {
      ++counters_.rx_frames;
    }
    out[count++] = f;
  }
  return count;
}

bool SocketcanTransport::restart() {
  close();
  std::string ignored;
  return open_socket(ignored);
}

}  // namespace sonoservo::can
