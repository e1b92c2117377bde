#include "sonoservo/protocol_io/keyfile.hpp"

#include "sonoservo/protocol_io/errno_text.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace sonoservo::protocol_io {
namespace {

std::string sys_error(const std::string& what, const std::string& path) {
  return what + " '" + path + "': " + errno_text(errno);
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string to_hex(const unsigned char* p, std::size_t n) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s;
  s.reserve(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    s.push_back(kDigits[p[i] >> 4]);
    s.push_back(kDigits[p[i] & 0xF]);
  }
  return s;
}

}  // namespace

bool load_key_file(const std::string& path, protocol::Key& key, std::string& error) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) {
    if (errno == ENOENT) {
      error =
          "key file '" + path + "' does not exist (create one with: sonoservo keygen " + path + ")";
    } else {
      error = sys_error("cannot open key file", path);
    }
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    error = sys_error("cannot stat key file", path);
    ::close(fd);
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    error = "key file '" + path + "' is not a regular file";
    ::close(fd);
    return false;
  }
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    (void)std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    error = std::string("permissions ") + mode + " for key file '" + path +
            "' are too open: it must not be accessible by group or others (run: chmod 600 " + path +
            ")";
    ::close(fd);
    return false;
  }
  std::array<char, 2 * protocol::kKeySize + 3> buf{};
  const ssize_t n = ::read(fd, buf.data(), buf.size());
  ::close(fd);
  if (n < 0) {
    error = sys_error("cannot read key file", path);
    return false;
  }
  std::size_t len = static_cast<std::size_t>(n);
  if (len > 0 && buf[len - 1] == '\n') --len;
  if (len > 0 && buf[len - 1] == '\r') --len;
  if (len != 2 * protocol::kKeySize) {
    error = "key file '" + path + "' has the wrong size: expected " +
            std::to_string(2 * protocol::kKeySize) + " hex digits (a " +
            std::to_string(protocol::kKeySize) + "-byte key)";
    return false;
  }
  for (std::size_t i = 0; i < protocol::kKeySize; ++i) {
    const int hi = hex_value(buf[2 * i]);
    const int lo = hex_value(buf[2 * i + 1]);
    if (hi < 0 || lo < 0) {
      error = "key file '" + path + "' is not hexadecimal at offset " + std::to_string(2 * i);
      sodium_memzero(buf.data(), buf.size());
      return false;
    }
    key[i] = static_cast<std::uint8_t>((hi << 4) | lo);
  }
  sodium_memzero(buf.data(), buf.size());
  return true;
}

bool write_key_file(const std::string& path, const protocol::Key& key, bool overwrite,
                    std::string& error) {
  struct stat st {};
  if (!overwrite && ::lstat(path.c_str(), &st) == 0) {
    error = "key file '" + path + "' already exists (pass --force to replace it)";
    return false;
  }
  const std::string tmp = path + ".tmp";
  ::unlink(tmp.c_str());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    error = sys_error("cannot create", tmp);
    return false;
  }
  std::string text = to_hex(key.data(), key.size()) + "\n";
  const bool wrote = ::fchmod(fd, 0600) == 0 &&
                     ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) &&
                     ::fsync(fd) == 0;
  sodium_memzero(text.data(), text.size());
  if (!wrote) {
    error = sys_error("cannot write", tmp);
    ::close(fd);
    ::unlink(tmp.c_str());
    return false;
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    error = sys_error("cannot rename into place", path);
    ::unlink(tmp.c_str());
    return false;
  }
  return true;
}

std::string key_fingerprint(const protocol::Key& key) {
  std::array<unsigned char, 8> h{};
  static constexpr unsigned char kLabel[] = "sonoservo key fingerprint";
  crypto_generichash(h.data(), h.size(), kLabel, sizeof kLabel - 1, key.data(), key.size());
  return to_hex(h.data(), h.size());
}

}  // namespace sonoservo::protocol_io
