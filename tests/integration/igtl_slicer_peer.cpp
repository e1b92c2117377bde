// A stand-in for 3D Slicer's OpenIGTLink connector, built only from the OpenIGTLink library's
// own classes (no sonoservo code): it connects to a server, sends one POINT target (device
// "Target", as Slicer sends a markup), then receives for a while and counts the TRANSFORMs of
// one device that come back (the tracked instrument Slicer would show). Given a second target,
// it sends that one halfway through as TRANSFORM "TargetToImage" (a transform node as target).
//
// Usage: igtl_slicer_peer HOST PORT X Y Z SECONDS [DEVICE [X2 Y2 Z2]]
// Prints "peer: N DEVICE transforms, last translation (x, y, z)"; exit 0 when N > 0, 1 when
// none came, 2 on bad arguments or no connection.
#include <igtlClientSocket.h>
#include <igtlMessageHeader.h>
#include <igtlOSUtil.h>
#include <igtlPointMessage.h>
#include <igtlTransformMessage.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

// Reads exactly n bytes, retrying the socket's receive timeouts until `deadline` (with a
// timeout set, the library may return part of what was asked). 1: done; 0: closed or error;
// -1: the deadline passed with nothing read.
int read_fully(igtl::ClientSocket& s, void* buf, int n, Clock::time_point deadline) {
  auto* p = static_cast<char*>(buf);
  int got = 0;
  while (got < n) {
    const int r = s.Receive(p + got, n - got);
    if (r == 0) return 0;
    if (r > 0) {
      got += r;
    } else if (Clock::now() >= deadline) {
      if (got == 0) return -1;
      if (Clock::now() >= deadline + std::chrono::seconds(2)) return 0;  // stuck mid-message
    }
  }
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 7) {
    std::fprintf(stderr, "usage: igtl_slicer_peer HOST PORT X Y Z SECONDS [DEVICE [X2 Y2 Z2]]\n");
    return 2;
  }
  const std::string device = argc > 7 ? argv[7] : "InstrumentToImage";
  igtl::ClientSocket::Pointer socket = igtl::ClientSocket::New();
  // The server may still be starting: a few tries, 100 ms apart.
  bool connected = false;
  for (int i = 0; i < 50 && !connected; ++i) {
    connected = socket->ConnectToServer(argv[1], std::atoi(argv[2])) == 0;
    if (!connected) igtl::Sleep(100);
  }
  if (!connected) {
    std::fprintf(stderr, "igtl_slicer_peer: cannot connect to %s:%s\n", argv[1], argv[2]);
    return 2;
  }
  socket->SetReceiveTimeout(200);

  igtl::PointMessage::Pointer point = igtl::PointMessage::New();
  point->SetDeviceName("Target");
  igtl::PointElement::Pointer e = igtl::PointElement::New();
  e->SetName("F-1");
  e->SetGroupName("Fiducial");
  e->SetPosition(std::strtof(argv[3], nullptr), std::strtof(argv[4], nullptr),
                 std::strtof(argv[5], nullptr));
  e->SetRadius(2.0f);
  point->AddPointElement(e);
  point->Pack();
  if (socket->Send(point->GetPackPointer(), point->GetPackSize()) != 1) {
    std::fprintf(stderr, "igtl_slicer_peer: sending the POINT failed\n");
    return 2;
  }

  const Clock::time_point end =
      Clock::now() +
      std::chrono::milliseconds(static_cast<long>(1000 * std::strtod(argv[6], nullptr)));
  int count = 0;
  float last[3] = {0, 0, 0};
  igtl::MessageHeader::Pointer h = igtl::MessageHeader::New();
  std::vector<char> skip;
  const bool second = argc > 10;
  const Clock::time_point halfway = Clock::now() + (end - Clock::now()) / 2;
  bool second_sent = false;
  while (Clock::now() < end) {
    if (second && !second_sent && Clock::now() >= halfway) {
      igtl::TransformMessage::Pointer target = igtl::TransformMessage::New();
      target->SetDeviceName("TargetToImage");
      igtl::Matrix4x4 m;
      igtl::IdentityMatrix(m);
      m[0][3] = std::strtof(argv[8], nullptr);
      m[1][3] = std::strtof(argv[9], nullptr);
      m[2][3] = std::strtof(argv[10], nullptr);
      target->SetMatrix(m);
      target->Pack();
      if (socket->Send(target->GetPackPointer(), target->GetPackSize()) != 1) {
        std::fprintf(stderr, "igtl_slicer_peer: sending the TRANSFORM failed\n");
        return 2;
      }
      second_sent = true;
    }
    h->InitPack();
    const int r = read_fully(*socket, h->GetPackPointer(), h->GetPackSize(), end);
    if (r < 0) continue;  // nothing yet
    if (r == 0) break;    // closed
    if ((h->Unpack() & igtl::MessageHeader::UNPACK_HEADER) == 0) break;
    if (std::string(h->GetDeviceType()) != "TRANSFORM" || device != h->GetDeviceName()) {
      skip.resize(static_cast<std::size_t>(h->GetBodySizeToRead()));
      if (!skip.empty() && read_fully(*socket, skip.data(), static_cast<int>(skip.size()),
                                      Clock::now() + std::chrono::seconds(2)) != 1) {
        break;
      }
      continue;
    }
    igtl::TransformMessage::Pointer t = igtl::TransformMessage::New();
    t->SetMessageHeader(h);
    t->AllocatePack();
    if (read_fully(*socket, t->GetPackBodyPointer(), t->GetPackBodySize(),
                   Clock::now() + std::chrono::seconds(2)) != 1) {
      break;
    }
    if ((t->Unpack(1) & igtl::MessageHeader::UNPACK_BODY) == 0) continue;  // CRC mismatch
    t->GetPosition(last);
    ++count;
  }
  socket->CloseSocket();
  std::printf("peer: %d %s transforms, last translation (%.2f, %.2f, %.2f)\n", count,
              device.c_str(), last[0], last[1], last[2]);
  return count > 0 ? 0 : 1;
}
