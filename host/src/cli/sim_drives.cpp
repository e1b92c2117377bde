#include "cli/sim_drives.hpp"

#include <poll.h>

#include <array>
#include <cstdio>
#include <set>

#include "board/board_loader.hpp"
#include "cli/cli_common.hpp"
#include "sim_drives/fault_command.hpp"
#include "sim_drives/io/canopen_server.hpp"
#include "sim_drives/io/control_socket.hpp"
#include "sim_drives/io/serve_util.hpp"
#if SONOSERVO_HAVE_SIM_MODBUS
#include "sim_modbus/modbus_sim_drives.hpp"
#endif

#ifndef SONOSERVO_DEFAULT_BOARD
#define SONOSERVO_DEFAULT_BOARD "boards/sim3.yaml"
#endif

namespace sonoservo::host {
namespace {

namespace sd = sim_drives;

bool modbus_kind(sd::FaultKind k) {
  switch (k) {
    case sd::FaultKind::kSilent:
    case sd::FaultKind::kAnswer:
    case sd::FaultKind::kDriveFault:
    case sd::FaultKind::kDelay:
    case sd::FaultKind::kException:
    case sd::FaultKind::kDisconnect:
    case sd::FaultKind::kClear:
    case sd::FaultKind::kStatus:
      return true;
    default:
      return false;
  }
}

#if SONOSERVO_HAVE_SIM_MODBUS
/// Applies a command to the Modbus simulator; returns the reply line.
std::string apply_modbus(const sd::FaultCommand& c, const fw::Board& board, ModbusSimDrives& sim) {
  if (!modbus_kind(c.kind)) return "error: not a Modbus fault (--protocol canopen has it)";
  if (c.kind == sd::FaultKind::kStatus) {
    std::string s = "ok served=" + std::to_string(sim.requests_served()) +
                    " refused=" + std::to_string(sim.requests_refused()) + " q=";
    for (std::size_t i = 0; i < board.n_joints; ++i) {
      if (i > 0) s += ',';
      std::array<char, 32> b{};
      std::snprintf(b.data(), b.size(), "%.4f", sim.true_position(i));
      s += b.data();
    }
    return s;
  }
  if (c.kind == sd::FaultKind::kDelay) {
    sim.inject(ModbusSimFault::kDelay, 0, static_cast<std::int32_t>(c.amount));
    std::array<char, 48> b{};
    std::snprintf(b.data(), b.size(), "ok delay %g ms", c.amount);
    return b.data();
  }
  if (c.kind == sd::FaultKind::kClear) {
    sim.inject(ModbusSimFault::kNone, 0);
    return "ok clear";
  }
  if (c.kind == sd::FaultKind::kDisconnect) {
    sim.inject(ModbusSimFault::kDisconnect, 0);
    return "ok disconnect";
  }
  std::size_t joint = board.n_joints;
  for (std::size_t i = 0; i < board.n_joints; ++i) {
    if (board.joints[i].bus_node_id == c.node) joint = i;
  }
  if (joint == board.n_joints) return "error: no drive with unit id " + std::to_string(c.node);
  const auto value = static_cast<std::int32_t>(c.code);
  switch (c.kind) {
    case sd::FaultKind::kSilent:
      sim.inject(ModbusSimFault::kSilent, joint);
      return "ok silent " + std::to_string(c.node);
    case sd::FaultKind::kAnswer:  // the Modbus simulator clears faults on every unit at once
      sim.inject(ModbusSimFault::kNone, joint);
      return "ok answer " + std::to_string(c.node) + " (faults cleared on every unit)";
    case sd::FaultKind::kDriveFault:
      sim.inject(ModbusSimFault::kDriveFault, joint, value);
      return "ok drive-fault " + std::to_string(c.node);
    case sd::FaultKind::kException:
      sim.inject(ModbusSimFault::kException, joint, value);
      return "ok exception " + std::to_string(c.node) + " " + std::to_string(value);
    default:
      return "error: unhandled command";
  }
}

int run_modbus(const fw::Board& board, const SimDrivesOptions& opt,
               std::vector<sd::ScheduledFault> faults) {
  ModbusSimConfig cfg;
  cfg.listen = opt.modbus_listen;
  ModbusSimDrives sim(board, cfg);
  std::string error;
  if (!sim.start(error)) {
    std::fprintf(stderr, "sonoservo sim drives: %s\n", error.c_str());
    return 1;
  }
  sd::ControlSocket control;
  if (!opt.control_path.empty() && !control.open(opt.control_path, error)) {
    std::fprintf(stderr, "sonoservo sim drives: %s\n", error.c_str());
    return 1;
  }
  if (!opt.ready_file.empty() &&
      !sd::write_ready_file(opt.ready_file, std::to_string(sim.port()))) {
    std::fprintf(stderr, "sonoservo sim drives: cannot write ready file '%s'\n",
                 opt.ready_file.c_str());
    return 1;
  }
  if (!opt.quiet) {
    std::fprintf(stderr, "sonoservo sim drives: %zu Modbus drives on TCP port %u; control %s\n",
                 board.n_joints, sim.port(),
                 opt.control_path.empty() ? "none" : opt.control_path.c_str());
  }
  std::uint64_t injected = 0;
  const auto apply = [&](const sd::FaultCommand& c) {
    std::string reply = apply_modbus(c, board, sim);
    if (c.kind != sd::FaultKind::kStatus && reply.rfind("ok", 0) == 0) ++injected;
    if (!opt.quiet && c.kind != sd::FaultKind::kStatus) {
      std::fprintf(stderr, "sonoservo sim drives: %s\n", reply.c_str());
    }
    return reply;
  };
  const std::int64_t t0 = sd::mono_ns();
  std::vector<pollfd> fds;
  while (!sd::stop_requested()) {
    const double elapsed_s = static_cast<double>(sd::mono_ns() - t0) * 1e-9;
    if (opt.duration_s > 0.0 && elapsed_s >= opt.duration_s) break;
    for (sd::ScheduledFault& f : faults) {
      if (!f.done && elapsed_s >= f.at_s) {
        f.done = true;
        apply(f.command);
      }
    }
    control.service([&](const std::string& line) {
      sd::FaultCommand c;
      std::string err;
      if (!sd::parse_fault_command(line, c, err)) return "error: " + err;
      return apply(c);
    });
    fds.clear();
    control.add_pollfds(fds);
    (void)::poll(fds.data(), fds.size(), 5);
  }
  sim.stop();
  if (!opt.ready_file.empty()) (void)std::remove(opt.ready_file.c_str());
  if (!opt.quiet) {
    std::fprintf(stderr,
                 "sonoservo sim drives: %llu requests served, %llu refused; %llu faults "
                 "injected\n",
                 static_cast<unsigned long long>(sim.requests_served()),
                 static_cast<unsigned long long>(sim.requests_refused()),
                 static_cast<unsigned long long>(injected));
  }
  return 0;
}
#endif

}  // namespace

std::string default_sim_drives_board() {
  return SONOSERVO_DEFAULT_BOARD;
}

int run_sim_drives(const SimDrivesOptions& opt) {
  const bool canopen = opt.protocol == "canopen";
  if (!canopen && opt.protocol != "modbus") {
    return option_error("--protocol", "must be canopen or modbus (got '" + opt.protocol + "')");
  }
  if (!canopen && !opt.slcan_link.empty()) {
    return option_error("--slcan-link", "only with --protocol canopen");
  }
  if (!(opt.duration_s >= 0.0)) return option_error("--duration", "must be ≥ 0 seconds");
  const std::string path = opt.board_path.empty() ? default_sim_drives_board() : opt.board_path;
  fw::Board board;
  std::string error;
  if (!fw::load_board(path, board, error)) return option_error("--board", error);
  if (!board.has_sim || board.n_joints == 0) {
    return option_error("--board", path +
                                       ": every joint needs simulation parameters (a 'sim:' "
                                       "entry, as in boards/sim3.yaml) to be simulated");
  }
  std::set<unsigned> nodes;
  for (std::size_t i = 0; i < board.n_joints; ++i) {
    const unsigned id = board.joints[i].bus_node_id;
    if (id < 1 || id > 127 || !nodes.insert(id).second) {
      return option_error("--board", path + ": node ids must be distinct and 1 … 127 (joint " +
                                         std::to_string(i) + " has " + std::to_string(id) + ")");
    }
  }
  std::vector<sd::ScheduledFault> faults;
  for (const std::string& spec : opt.faults) {
    sd::ScheduledFault f;
    if (!sd::parse_fault_spec(spec, f, error)) return option_error("--fault", error);
    if (!canopen && !modbus_kind(f.command.kind)) {
      return option_error("--fault", "'" + spec + "' is not a Modbus fault");
    }
    if (canopen && (f.command.kind == sd::FaultKind::kException ||
                    f.command.kind == sd::FaultKind::kDisconnect)) {
      return option_error("--fault", "'" + spec + "' is a Modbus fault (--protocol modbus)");
    }
    if (f.command.node != 0 && nodes.count(f.command.node) == 0) {
      return option_error(
          "--fault", "'" + spec + "': the board has no node " + std::to_string(f.command.node));
    }
    faults.push_back(f);
  }
  sd::install_stop_signals();
  // Before any thread starts (the Modbus server's inherits it).
  if (opt.rt_priority > 0 && !sd::set_realtime(opt.rt_priority, error)) {
    std::fprintf(stderr,
                 "sonoservo sim drives: warning: %s; running without real-time "
                 "scheduling\n",
                 error.c_str());
  }
  if (!canopen) {
#if SONOSERVO_HAVE_SIM_MODBUS
    return run_modbus(board, opt, faults);
#else
    return option_error("--protocol", "modbus: this build has no Modbus simulator");
#endif
  }
  sd::CanopenServerOptions so;
  so.link_path = opt.slcan_link;
  so.control_path = opt.control_path;
  so.ready_file = opt.ready_file;
  so.faults = faults;
  so.seed = opt.seed != 0 ? opt.seed : static_cast<std::uint64_t>(sd::mono_ns());
  so.duration_s = opt.duration_s;
  so.quiet = opt.quiet;
  sd::CanopenServerSummary s;
  const int rc = sd::run_canopen_server(board, so, s);
  if (rc == 0 && !opt.quiet) {
    std::fprintf(
        stderr,
        "sonoservo sim drives: frames in %llu, out %llu; malformed %llu, refused %llu; "
        "SDO transfers %llu; faults injected %llu (lines corrupted %llu, truncated "
        "%llu); bytes dropped %llu; seed %llu\n",
        static_cast<unsigned long long>(s.frames_in), static_cast<unsigned long long>(s.frames_out),
        static_cast<unsigned long long>(s.malformed), static_cast<unsigned long long>(s.refused),
        static_cast<unsigned long long>(s.sdo_transfers),
        static_cast<unsigned long long>(s.faults_injected),
        static_cast<unsigned long long>(s.corrupted), static_cast<unsigned long long>(s.truncated),
        static_cast<unsigned long long>(s.bytes_dropped), static_cast<unsigned long long>(so.seed));
  }
  return rc;
}

}  // namespace sonoservo::host
