// A pseudo-terminal standing in for a USB-CAN adapter's tty: the simulator owns the master
// side; the slave (/dev/pts/N) is what the controller opens, through an optional symlink at a
// path of the user's choosing (removed again on close). The slave starts in raw mode, and the
// simulator keeps one slave descriptor open so the master never sees a hang-up when the
// controller closes and reopens the port.
#pragma once

#include <string>

namespace sonoservo::host::sim_drives {

class PtyLink {
 public:
  PtyLink() = default;
  ~PtyLink() { close(); }
  PtyLink(const PtyLink&) = delete;
  PtyLink& operator=(const PtyLink&) = delete;

  /// Creates the pty (non-blocking master) and, when `link_path` is not empty, a symlink there
  /// to the slave. A stale symlink at that path is replaced; any other file is an error.
  bool open(const std::string& link_path, std::string& error);
  /// Closes both sides and removes the symlink if it still points at our slave.
  void close();

  /// Drops what was written to the master but not read on the slave side (nobody has the
  /// port open, or the reader stalled): a reopening controller then starts on fresh lines.
  void discard_unread();

  [[nodiscard]] int master_fd() const { return master_; }
  [[nodiscard]] const std::string& slave_path() const { return slave_path_; }
  [[nodiscard]] const std::string& link_path() const { return link_path_; }

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
  std::string link_path_;
};

}  // namespace sonoservo::host::sim_drives
