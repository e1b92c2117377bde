#include "cli/sim_controller.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "cli/spawn.hpp"
#include "sonoservo/protocol/mac.hpp"
#include "sonoservo/protocol_io/keyfile.hpp"
#include "sonoservo/protocol_io/sim_truth.hpp"

namespace sonoservo::host {

struct SimController::Impl {
  std::filesystem::path dir;
  std::string truth_path;
  std::string program;
  ChildProcess child;
  protocol_io::SimTruthReader truth;
  int port = 0;

  ~Impl() {
    child.stop(2000);
    std::error_code ec;
    if (!dir.empty()) std::filesystem::remove_all(dir, ec);
    if (!truth_path.empty()) std::filesystem::remove(truth_path, ec);
  }
};

SimController::SimController() : impl_(std::make_unique<Impl>()) {}
SimController::~SimController() = default;

bool SimController::start(const SimControllerOptions& opt, std::string& error) {
  Impl& m = *impl_;
  if (!protocol::crypto_init()) {
    error = "libsodium failed to initialise";
    return false;
  }
  if (!std::filesystem::exists(opt.key)) {
    protocol::Key key{};
    protocol::random_bytes(key);
    if (!protocol_io::write_key_file(opt.key, key, false, error)) return false;
  }
  char tmpl[] = "/tmp/sonoservo-world-XXXXXX";
  if (::mkdtemp(tmpl) == nullptr) {
    error = "cannot create a temporary directory";
    return false;
  }
  m.dir = tmpl;
  std::error_code ec;
  // The truth file on a tmpfs where there is one, so the controller's writes never cause page
  // faults from writeback (the controller warns otherwise).
  m.truth_path = (m.dir / "truth").string();
  if (std::filesystem::is_directory("/dev/shm", ec)) {
    m.truth_path = "/dev/shm/";
    m.truth_path.append(m.dir.filename().string()).append("-truth");
  }
  const std::string port_path =
      opt.ctl_port_file.empty() ? (m.dir / "port").string() : opt.ctl_port_file;
  std::filesystem::remove(port_path, ec);
  m.program = opt.ctl_path.empty() ? executable_dir() + "/sonoservo-ctl" : opt.ctl_path;
  std::vector<std::string> argv = {
      m.program,       "--board",     opt.board_path,    "--key",       opt.key,      "--listen",
      opt.listen,      "--port-file", port_path,         "--sim-truth", m.truth_path, "--quiet",
      "--rt-priority", "10",          "--overrun-limit", "50",          "--bus",      "sim"};
  if (!opt.ctl_log.empty()) {
    argv.emplace_back("--log");
    argv.push_back(opt.ctl_log);
  }
  if (!m.child.start(argv, error)) return false;
  bool opened = false;
  for (int i = 0; i < 500 && (!opened || m.port == 0); ++i) {  // up to 5 s
    if (!opened) opened = m.truth.open(m.truth_path, error);
    if (m.port == 0) {
      std::ifstream f(port_path);
      if (!(f >> m.port)) m.port = 0;
    }
    if (!m.child.running()) break;
    if (!opened || m.port == 0) ::usleep(10'000);
  }
  if (!opened || m.port == 0) {
    error = m.program + " did not start (" + (opened ? "no port file" : error) + ")";
    return false;
  }
  return true;
}

bool SimController::read_truth(const fw::Board& board, fw::JointVector& q) {
  protocol_io::SimTruthSample s;
  if (!impl_->truth.read(s)) return false;
  q = fw::JointVector::Zero();
  for (std::size_t i = 0; i < s.n_joints && i < board.n_joints; ++i) {
    q[static_cast<Eigen::Index>(i)] = s.position[i];
  }
  return true;
}

bool SimController::running() {
  return impl_->child.running();
}
int SimController::stop(int timeout_ms) {
  return impl_->child.stop(timeout_ms);
}
int SimController::udp_port() const {
  return impl_->port;
}
int SimController::pid() const {
  return impl_->child.pid();
}
const std::string& SimController::program() const {
  return impl_->program;
}

}  // namespace sonoservo::host
