// Helpers for the OpenIGTLink tests: peers built only from the OpenIGTLink library's classes,
// bounded polling loops, and test volumes.
#pragma once

#include <igtlClientSocket.h>
#include <igtlImageMessage.h>
#include <igtlMessageHeader.h>
#include <igtlServerSocket.h>
#include <igtlTransformMessage.h>

#include <sys/socket.h>
#include <unistd.h>

#include <csignal>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "igtl/client.hpp"
#include "igtl/messages.hpp"
#include "igtl/server.hpp"

namespace igtl_test {

/// The library's Socket::Send does not pass MSG_NOSIGNAL: a pure-library peer writing to a
/// connection we dropped would get SIGPIPE.
inline void ignore_sigpipe() {
  std::signal(SIGPIPE, SIG_IGN);
}

/// The fd inside a library socket (protected there; read through a member pointer).
struct SocketFd : igtl::Socket {
  static int of(igtl::Socket& s) { return s.*(&SocketFd::m_SocketDescriptor); }
};

/// Closes a library socket for real: this library's CloseSocket() only shut()s the socket down
/// and never close()s it, so the port stays bound (and the fd leaks) until the process exits.
inline void close_library_socket(igtl::Socket& s) {
  const int fd = SocketFd::of(s);
  s.CloseSocket();  // shutdown(); sets the descriptor to -1
  if (fd >= 0) ::close(fd);
}

/// Closes a library connection with a reset (SO_LINGER 0), as a crashed server would, so that
/// no TIME_WAIT keeps the port: the library's ServerSocket does not set SO_REUSEADDR and could
/// not listen on the port again for a minute after a graceful close.
inline void close_with_reset(igtl::Socket& s) {
  const linger l{1, 0};
  (void)::setsockopt(SocketFd::of(s), SOL_SOCKET, SO_LINGER, &l, sizeof l);
  close_library_socket(s);
}

/// Polls `ep` (Server or Client) in rounds of `round_ms` until `done(out)` or `max_rounds`.
template <class Endpoint>
bool poll_until(Endpoint& ep, std::vector<sonoservo::igtl::Message>& out,
                const std::function<bool()>& done, int max_rounds = 200, int round_ms = 10) {
  for (int i = 0; i < max_rounds; ++i) {
    if (done()) return true;
    ep.poll(out, round_ms);
  }
  return done();
}

/// A pure-library client connected to 127.0.0.1:port (receive timeout 2 s).
inline igtl::ClientSocket::Pointer library_client(int port) {
  igtl::ClientSocket::Pointer s = igtl::ClientSocket::New();
  if (s->ConnectToServer("127.0.0.1", port) != 0) return nullptr;
  s->SetReceiveTimeout(2000);
  return s;
}

/// Sends a packed library message; true when all bytes went.
inline bool library_send(igtl::Socket& s, igtl::MessageBase& m) {
  return s.Send(m.GetPackPointer(), m.GetPackSize()) == 1;
}

/// Receives one message with the library (header then body, CRC checked) into `msg` when its
/// type matches; returns the Unpack flags, or 0 when nothing came.
inline int library_receive(igtl::Socket& s, igtl::MessageBase& msg, std::string& type) {
  igtl::MessageHeader::Pointer h = igtl::MessageHeader::New();
  h->InitPack();
  if (s.Receive(h->GetPackPointer(), h->GetPackSize()) != h->GetPackSize()) return 0;
  if ((h->Unpack() & igtl::MessageHeader::UNPACK_HEADER) == 0) return 0;
  type = h->GetDeviceType();
  if (type != msg.GetDeviceType()) {
    s.Skip(h->GetBodySizeToRead());
    return 0;
  }
  msg.SetMessageHeader(h);
  msg.AllocatePack();
  if (s.Receive(msg.GetPackBodyPointer(), msg.GetPackBodySize()) != msg.GetPackBodySize()) return 0;
  return msg.Unpack(1);
}

/// A u8 volume with a recognisable pattern, identity direction, centred origin.
inline sonoservo::volume::Volume test_volume(std::size_t nx, std::size_t ny, std::size_t nz,
                                             const Eigen::Vector3d& spacing) {
  sonoservo::volume::VolumeGeometry g;
  g.dims = {nx, ny, nz};
  g.spacing_mm = spacing;
  g.origin_mm =
      -spacing.cwiseProduct(Eigen::Vector3d(
          static_cast<double>(nx - 1), static_cast<double>(ny - 1), static_cast<double>(nz - 1))) /
      2.0;
  sonoservo::volume::Volume v;
  v.reset(g, sonoservo::volume::ElementType::kU8);
  auto* p = reinterpret_cast<std::uint8_t*>(v.voxels.data());
  for (std::size_t i = 0; i < g.voxel_count(); ++i) p[i] = static_cast<std::uint8_t>(i * 7 + 3);
  return v;
}

/// A rigid transform with every entry non-trivial.
inline Eigen::Isometry3d test_pose(double angle, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

template <class T>
std::vector<const T*> of_type(const std::vector<sonoservo::igtl::Message>& v) {
  std::vector<const T*> r;
  r.reserve(v.size());
  for (const auto& m : v) {
    if (const T* p = std::get_if<T>(&m)) r.push_back(p);
  }
  return r;
}

}  // namespace igtl_test
