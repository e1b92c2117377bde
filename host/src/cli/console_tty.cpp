#include "cli/console_tty.hpp"

#include <poll.h>
#include <unistd.h>

#include <array>
#include <csignal>
#include <cstddef>

namespace sonoservo::host {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;

constexpr std::array<int, 3> kSignals{SIGINT, SIGTERM, SIGHUP};
std::array<struct sigaction, kSignals.size()> g_previous{};
bool g_installed = false;

void on_signal(int sig) {
  g_interrupted = sig;
}

}  // namespace

void install_signal_handlers() {
  if (g_installed) return;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: poll() returns at once with EINTR
  for (std::size_t i = 0; i < kSignals.size(); ++i) ::sigaction(kSignals[i], &sa, &g_previous[i]);
  g_installed = true;
}

void restore_signal_handlers() {
  if (!g_installed) return;
  for (std::size_t i = 0; i < kSignals.size(); ++i) {
    ::sigaction(kSignals[i], &g_previous[i], nullptr);
  }
  g_installed = false;
}

bool interrupted() {
  return g_interrupted != 0;
}

int last_signal() {
  return static_cast<int>(g_interrupted);
}

void clear_interrupt() {
  g_interrupted = 0;
}

Terminal::Terminal(int fd) : fd_(fd) {
  tty_ = ::isatty(fd_) == 1 && ::tcgetattr(fd_, &saved_) == 0;
}

Terminal::~Terminal() {
  depth_ = 0;
  end_keys();
}

Terminal::Line Terminal::poll_line(std::string& line, int timeout_ms) {
  for (;;) {
    const std::size_t nl = buf_.find('\n');
    if (nl != std::string::npos) {
      line = buf_.substr(0, nl);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      buf_.erase(0, nl + 1);
      return Line::kLine;
    }
    if (eof_) {
      if (buf_.empty()) return Line::kEnd;
      line = buf_;
      buf_.clear();
      return Line::kLine;
    }
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r <= 0) return Line::kNone;  // timeout, or EINTR (the caller checks interrupted())
    std::array<char, 512> chunk{};
    const ssize_t n = ::read(fd_, chunk.data(), chunk.size());
    if (n < 0) return Line::kNone;
    if (n == 0) {
      eof_ = true;
      continue;
    }
    buf_.append(chunk.data(), static_cast<std::size_t>(n));
    timeout_ms = 0;  // more may follow at once; do not wait again for this call
  }
}

void Terminal::begin_keys() {
  ++depth_;
  if (!tty_ || raw_) return;
  termios t = saved_;
  t.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);  // ISIG kept: Ctrl-C still signals
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  ::tcflush(fd_, TCIFLUSH);  // a key typed before the motion began must not stop it
  if (::tcsetattr(fd_, TCSANOW, &t) == 0) raw_ = true;
}

bool Terminal::key_pressed() {
  if (interrupted()) return true;
  if (!tty_) return false;
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, 0) <= 0) return false;
  std::array<char, 64> chunk{};
  const ssize_t n = ::read(fd_, chunk.data(), chunk.size());
  return n > 0;
}

void Terminal::end_keys() {
  if (depth_ > 0) --depth_;
  if (!raw_ || depth_ > 0) return;
  ::tcsetattr(fd_, TCSANOW, &saved_);
  raw_ = false;
}

}  // namespace sonoservo::host
