#include "cli/spawn.hpp"

#include "sonoservo/protocol_io/errno_text.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <ctime>

extern char** environ;

namespace sonoservo::host {

ChildProcess::~ChildProcess() {
  if (pid_ > 0) stop(1000);
}

bool ChildProcess::start(const std::vector<std::string>& argv, std::string& error) {
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const int rc = ::posix_spawn(&pid_, args[0], nullptr, nullptr, args.data(), environ);
  if (rc != 0) {
    error = "cannot start '" + argv[0] + "': " + protocol_io::errno_text(rc);
    pid_ = -1;
    return false;
  }
  return true;
}

bool ChildProcess::running() {
  if (pid_ <= 0) return false;
  int st = 0;
  const pid_t r = ::waitpid(pid_, &st, WNOHANG);
  if (r == pid_) {
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    pid_ = -1;
    return false;
  }
  return true;
}

int ChildProcess::stop(int timeout_ms) {
  if (pid_ <= 0) return status_;
  ::kill(pid_, SIGTERM);
  for (int waited = 0; waited < timeout_ms; waited += 10) {
    if (!running()) return status_;
    const timespec ts{0, 10'000'000};
    ::nanosleep(&ts, nullptr);
  }
  ::kill(pid_, SIGKILL);
  int st = 0;
  ::waitpid(pid_, &st, 0);
  pid_ = -1;
  status_ = -1;
  return status_;
}

std::string executable_dir() {
  std::array<char, 4096> buf{};
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) return "";
  std::string p(buf.data(), static_cast<std::size_t>(n));
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? "" : p.substr(0, slash);
}

}  // namespace sonoservo::host
