// The controller of `sonoservo sim world` (both scenes): `sonoservo-ctl` started on a board's
// simulated joints (--bus sim, whatever bus the board names) with --sim-truth, so the world can
// read the plant's true joints every cycle. Creates the key file when absent, waits (bounded)
// for the controller's UDP port and truth file, and removes its temporary files however it
// ends.
#pragma once

#include <memory>
#include <string>

#include "board/board.hpp"

namespace sonoservo::host {

struct SimControllerOptions {
  std::string ctl_path;       ///< sonoservo-ctl (empty: beside this executable)
  std::string board_path;     ///< the board file the controller loads
  std::string key;            ///< pre-shared key file (created with a fresh key when absent)
  std::string listen;         ///< the controller's UDP address HOST:PORT
  std::string ctl_port_file;  ///< write the controller's UDP port here (empty: a temporary)
  std::string ctl_log;        ///< the controller's event log (empty: none)
};

class SimController {
 public:
  SimController();
  ~SimController();  ///< stops the controller (if running) and removes the temporary files
  SimController(const SimController&) = delete;
  SimController& operator=(const SimController&) = delete;

  /// Starts the controller and waits up to 5 s for its port and truth file. False with a
  /// sentence.
  bool start(const SimControllerOptions& opt, std::string& error);
  /// The plant's true joint positions [board joint units]; false while none is published.
  bool read_truth(const fw::Board& board, fw::JointVector& q);
  [[nodiscard]] bool running();
  /// SIGTERM, then SIGKILL after `timeout_ms`; the exit status or −1.
  int stop(int timeout_ms);
  [[nodiscard]] int udp_port() const;
  [[nodiscard]] int pid() const;
  [[nodiscard]] const std::string& program() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sonoservo::host
