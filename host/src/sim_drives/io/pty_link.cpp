#include "sim_drives/io/pty_link.hpp"

#include "sonoservo/protocol_io/errno_text.hpp"

#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

namespace sonoservo::host::sim_drives {
namespace {

std::string errno_text(const char* what) {
  std::string s = what;
  s += ": ";
  s += protocol_io::errno_text(errno);
  return s;
}

}  // namespace

bool PtyLink::open(const std::string& link_path, std::string& error) {
  close();
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (master_ < 0) {
    error = errno_text("posix_openpt");
    return false;
  }
  std::array<char, 128> name{};
  if (::grantpt(master_) != 0 || ::unlockpt(master_) != 0 ||
      ::ptsname_r(master_, name.data(), name.size()) != 0) {
    error = errno_text("pty setup");
    close();
    return false;
  }
  slave_path_ = name.data();
  slave_ = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (slave_ < 0) {
    error = errno_text(slave_path_.c_str());
    close();
    return false;
  }
  termios t{};
  if (::tcgetattr(slave_, &t) == 0) {
    ::cfmakeraw(&t);
    ::cfsetispeed(&t, B115200);
    ::cfsetospeed(&t, B115200);
    (void)::tcsetattr(slave_, TCSANOW, &t);
  }
  if (!link_path.empty()) {
    struct stat st {};
    if (::lstat(link_path.c_str(), &st) == 0) {
      if (!S_ISLNK(st.st_mode)) {
        error = link_path + ": exists and is not a symlink (refusing to replace it)";
        close();
        return false;
      }
      (void)::unlink(link_path.c_str());
    }
    if (::symlink(slave_path_.c_str(), link_path.c_str()) != 0) {
      error = errno_text(link_path.c_str());
      close();
      return false;
    }
    link_path_ = link_path;
  }
  return true;
}

void PtyLink::discard_unread() {
  if (slave_ >= 0) (void)::tcflush(slave_, TCIFLUSH);
}

void PtyLink::close() {
  if (!link_path_.empty()) {
    std::array<char, 256> target{};
    const ssize_t n = ::readlink(link_path_.c_str(), target.data(), target.size() - 1);
    if (n > 0 && std::string(target.data(), static_cast<std::size_t>(n)) == slave_path_) {
      (void)::unlink(link_path_.c_str());
    }
    link_path_.clear();
  }
  if (slave_ >= 0) ::close(slave_);
  if (master_ >= 0) ::close(master_);
  slave_ = master_ = -1;
}

}  // namespace sonoservo::host::sim_drives
