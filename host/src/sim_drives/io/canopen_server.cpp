#include "sim_drives/io/canopen_server.hpp"

#include <poll.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <memory>

#include "sim_drives/drive_network.hpp"
#include "sim_drives/io/control_socket.hpp"
#include "sim_drives/io/pty_link.hpp"
#include "sim_drives/io/serve_util.hpp"
#include "sim_drives/slcan_adapter.hpp"

namespace sonoservo::host::sim_drives {
namespace {

constexpr std::size_t kMaxPendingOut = std::size_t{64} * 1024;
constexpr std::size_t kStalePending = std::size_t{16} * 1024;

/// The drives, the adapter and the pty, wired together.
class Server {
 public:
  Server(const fw::Board& board, const CanopenServerOptions& opt)
      : opt_(opt), net_(board), adapter_(opt.seed) {}

  bool open(std::string& error) {
    if (!pty_.open(opt_.link_path, error)) return false;
    if (!opt_.control_path.empty() && !control_.open(opt_.control_path, error)) return false;
    return true;
  }

  [[nodiscard]] const PtyLink& pty() const { return pty_; }

  void run(CanopenServerSummary& summary) {
    const std::int64_t t0 = mono_ns();
    net_.power_on(t0);
    forward_bus(t0);
    std::vector<pollfd> fds;
    std::array<std::uint8_t, 4096> buf{};
    while (!stop_requested()) {
      std::int64_t now = mono_ns();
      const double elapsed_s = static_cast<double>(now - t0) * 1e-9;
      if (opt_.duration_s > 0.0 && elapsed_s >= opt_.duration_s) break;
      for (ScheduledFault& f : faults_) {
        if (f.done || elapsed_s < f.at_s) continue;
        f.done = true;
        apply(f.command, now);
      }
      read_host(buf, now);
      net_.advance(now);
      forward_bus(now);
      control_.service([&](const std::string& line) { return on_control(line); });
      flush_host(buf, mono_ns());
      // Sleep until the next plant step or the next delayed line, at most 1 ms.
      now = mono_ns();
      std::int64_t wake = std::min(net_.next_step_ns(), now + 1'000'000);
      std::int64_t due = 0;
      if (adapter_.next_due(due)) wake = std::min(wake, due);
      const std::int64_t wait = std::max<std::int64_t>(wake - now, 0);
      fds.clear();
      fds.push_back(pollfd{pty_.master_fd(), POLLIN, 0});
      if (!pending_out_.empty()) fds[0].events |= POLLOUT;
      control_.add_pollfds(fds);
      const timespec ts{static_cast<time_t>(wait / 1'000'000'000),
                        static_cast<long>(wait % 1'000'000'000)};
      (void)::ppoll(fds.data(), fds.size(), &ts, nullptr);
    }
    fill(summary);
  }

  void set_faults(const std::vector<ScheduledFault>& f) { faults_ = f; }

 private:
  void read_host(std::array<std::uint8_t, 4096>& buf, std::int64_t now) {
    for (int i = 0; i < 16; ++i) {
      const ssize_t n = ::read(pty_.master_fd(), buf.data(), buf.size());
      if (n <= 0) return;  // EAGAIN; EIO while no slave is open
      to_bus_.clear();
      adapter_.on_host_bytes(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)),
                             now, to_bus_);
      for (const can::CanFrame& f : to_bus_.frames()) {
        net_.receive(f, now);
        forward_bus(now);
      }
    }
  }

  void forward_bus(std::int64_t now) {
    for (const can::CanFrame& f : net_.output().frames()) adapter_.on_bus_frame(f, now);
    net_.output().clear();
  }

  void flush_host(std::array<std::uint8_t, 4096>& buf, std::int64_t now) {
    for (;;) {
      const std::size_t n = adapter_.take_due(now, buf);
      if (n == 0) break;
      if (pending_out_.size() + n > kMaxPendingOut) {
        bytes_dropped_ += n;  // nobody reads the pty: drop rather than block
        continue;
      }
      pending_out_.insert(pending_out_.end(), buf.begin(), buf.begin() + static_cast<long>(n));
    }
    while (!pending_out_.empty()) {
      const ssize_t w = ::write(pty_.master_fd(), pending_out_.data(), pending_out_.size());
      if (w <= 0) {
        // The slave's input queue is full: nobody has read for a while (about 100 ms of
        // traffic is waiting). Drop the stale lines so a controller that (re)opens the port
        // does not start on them.
        if (pending_out_.size() > kStalePending) {
          bytes_dropped_ += pending_out_.size();
          pending_out_.clear();
          pty_.discard_unread();
        }
        break;
      }
      pending_out_.erase(pending_out_.begin(), pending_out_.begin() + w);
    }
  }

  std::string apply(const FaultCommand& c, std::int64_t now) {
    std::string reply = apply_fault(c, net_, adapter_, now);
    forward_bus(now);
    if (c.kind != FaultKind::kStatus && reply.rfind("ok", 0) == 0) ++faults_injected_;
    if (!opt_.quiet && c.kind != FaultKind::kStatus) {
      std::fprintf(stderr, "sonoservo sim drives: %s\n", reply.c_str());
    }
    return reply;
  }

  std::string on_control(const std::string& line) {
    FaultCommand c;
    std::string error;
    if (!parse_fault_command(line, c, error)) return "error: " + error;
    return apply(c, mono_ns());
  }

  void fill(CanopenServerSummary& s) const {
    const SlcanAdapterCounters& a = adapter_.counters();
    s.frames_in = a.frames_to_bus;
    s.frames_out = a.frames_to_host;
    s.malformed = adapter_.decoder_counters().malformed + adapter_.decoder_counters().overlong;
    s.refused = a.refused;
    s.sdo_transfers = net_.sdo_transfers();
    s.faults_injected = faults_injected_;
    s.corrupted = a.corrupted;
    s.truncated = a.truncated;
    s.bytes_dropped = bytes_dropped_;
  }

  CanopenServerOptions opt_;
  DriveNetwork net_;
  SlcanAdapter adapter_;
  PtyLink pty_;
  ControlSocket control_;
  FrameList to_bus_;
  std::vector<ScheduledFault> faults_;
  std::vector<std::uint8_t> pending_out_;
  std::uint64_t faults_injected_ = 0;
  std::uint64_t bytes_dropped_ = 0;
};

}  // namespace

int run_canopen_server(const fw::Board& board, const CanopenServerOptions& opt,
                       CanopenServerSummary& summary) {
  // The network holds the plant and the drives' dictionaries (tens of kB): on the heap.
  auto server = std::make_unique<Server>(board, opt);
  std::string error;
  if (!server->open(error)) {
    std::fprintf(stderr, "sonoservo sim drives: %s\n", error.c_str());
    return 1;
  }
  server->set_faults(opt.faults);
  if (!opt.ready_file.empty() && !write_ready_file(opt.ready_file, server->pty().slave_path())) {
    std::fprintf(stderr, "sonoservo sim drives: cannot write ready file '%s'\n",
                 opt.ready_file.c_str());
    return 1;
  }
  if (!opt.quiet) {
    std::string nodes;
    for (std::size_t i = 0; i < board.n_joints; ++i) {
      if (i > 0) nodes += ',';
      nodes += std::to_string(board.joints[i].bus_node_id);
    }
    std::fprintf(stderr,
                 "sonoservo sim drives: %zu CiA 402 drives (nodes %s) behind SLCAN on %s%s%s; "
                 "control %s; seed %llu\n",
                 board.n_joints, nodes.c_str(), server->pty().slave_path().c_str(),
                 opt.link_path.empty() ? "" : " via ", opt.link_path.c_str(),
                 opt.control_path.empty() ? "none" : opt.control_path.c_str(),
                 static_cast<unsigned long long>(opt.seed));
  }
  server->run(summary);
  if (!opt.ready_file.empty()) (void)::unlink(opt.ready_file.c_str());
  return 0;
}

}  // namespace sonoservo::host::sim_drives
