#include "sonoservo/protocol_io/sim_truth.hpp"

#include "sonoservo/protocol_io/errno_text.hpp"

#include <fcntl.h>
#include <linux/magic.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/vfs.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <new>

namespace sonoservo::protocol_io {

namespace detail {

/// Payload words: time_ns, cycle, n_joints, position[8], velocity[8].
inline constexpr std::size_t kSimTruthWords = 3 + 2 * kSimTruthMaxJoints;

/// The mapped file. The header (up to `closed`) is written once, before the file is renamed into
/// place; afterwards only `closed`, `seq` and `word` change, always through atomics.
struct SimTruthFile {
  std::uint64_t magic = kSimTruthMagic;           // offset 0
  std::uint32_t version = kSimTruthVersion;       // 8
  std::uint32_t size = kSimTruthFileBytes;        // 12
  std::uint32_t board_id = 0;                     // 16
  std::uint32_t max_joints = kSimTruthMaxJoints;  // 20
  std::int32_t writer_pid = 0;                    // 24
  std::uint32_t reserved = 0;                     // 28
  std::atomic<std::uint64_t> closed{0};           // 32: 1 once the writer has gone
  alignas(64) std::atomic<std::uint64_t> seq{0};  // 64: 0 none yet, odd while writing
  std::array<std::atomic<std::uint64_t>, kSimTruthWords> word{};  // 72
};

static_assert(std::atomic<std::uint64_t>::is_always_lock_free,
              "the seqlock needs lock-free 64-bit atomics (shared between processes)");
static_assert(sizeof(SimTruthFile) == kSimTruthFileBytes, "file layout changed: bump the version");
static_assert(offsetof(SimTruthFile, version) == 8 && offsetof(SimTruthFile, size) == 12,
              "header layout is part of the format");

}  // namespace detail

namespace {

using detail::kSimTruthWords;
using detail::SimTruthFile;

constexpr std::size_t kPos = 3;
constexpr std::size_t kVel = 3 + kSimTruthMaxJoints;

std::string quoted(const std::string& path) {
  std::string s = "sim-truth file '";
  s.append(path).append("'");
  return s;
}

std::string sys_error(const std::string& path, const char* what) {
  const int err = errno;
  std::string s = quoted(path);
  s.append(": ").append(what).append(": ").append(errno_text(err));
  return s;
}

void unmap(const SimTruthFile* f) {
  // munmap takes a non-const pointer; the mapping is ours either way.
  ::munmap(const_cast<SimTruthFile*>(f), kSimTruthFileBytes);  // NOLINT(*-const-cast)
}

}  // namespace

// ---- writer --------------------------------------------------------------------------------

SimTruthWriter::~SimTruthWriter() {
  close();
}

void SimTruthWriter::close() noexcept {
  if (file_ == nullptr) return;
  file_->closed.store(1, std::memory_order_release);
  unmap(file_);
  file_ = nullptr;
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0 && static_cast<std::uint64_t>(st.st_dev) == dev_ &&
      static_cast<std::uint64_t>(st.st_ino) == ino_)
    ::unlink(path_.c_str());
}

bool SimTruthWriter::open(const std::string& path, std::uint32_t board_id, std::string& error) {
  close();
  std::string tmp = path;
  tmp.append(".tmp").append(std::to_string(::getpid()));
  int fd = ::open(tmp.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0 && errno == EEXIST) {  // left by a crashed process that had our pid
    ::unlink(tmp.c_str());
    fd = ::open(tmp.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  }
  if (fd < 0) {
    error = errno == ENOENT ? quoted(path) + ": cannot create it (does its folder exist?)"
                            : sys_error(path, "cannot create it");
    return false;
  }
  auto fail = [&](const char* what) {
    error = sys_error(path, what);
    ::close(fd);
    ::unlink(tmp.c_str());
    return false;
  };
  if (::ftruncate(fd, static_cast<off_t>(kSimTruthFileBytes)) != 0) return fail("cannot size it");
  struct stat st {};
  if (::fstat(fd, &st) != 0) return fail("cannot stat it");
  struct statfs fs {};
  on_tmpfs_ = ::fstatfs(fd, &fs) == 0 && fs.f_type == TMPFS_MAGIC;
  void* m = ::mmap(nullptr, kSimTruthFileBytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (m == MAP_FAILED) return fail("cannot map it");
  // Writing the whole layout here faults the page in before the loop publishes.
  auto* f = new (m) SimTruthFile();
  f->board_id = board_id;
  f->writer_pid = static_cast<std::int32_t>(::getpid());
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    error = sys_error(path, "cannot move it into place");
    unmap(f);
    ::unlink(tmp.c_str());
    return false;
  }
  file_ = f;
  path_ = path;
  dev_ = static_cast<std::uint64_t>(st.st_dev);
  ino_ = static_cast<std::uint64_t>(st.st_ino);
  seq_ = 0;
  published_ = 0;
  return true;
}

void SimTruthWriter::publish(const SimTruthSample& s) noexcept {
  if (file_ == nullptr) return;
  const std::size_t n = std::min<std::size_t>(s.n_joints, kSimTruthMaxJoints);
  auto& w = file_->word;
  // Seqlock without standalone fences (which ThreadSanitizer does not model): each payload
  // store is a release, so a reader that sees any new word also sees the odd sequence; on x86
  // release stores and acquire loads are plain moves.
  constexpr auto kRel = std::memory_order_release;
  file_->seq.store(++seq_, std::memory_order_relaxed);  // odd: writing
  w[0].store(std::bit_cast<std::uint64_t>(s.time_ns), kRel);
  w[1].store(s.cycle, kRel);
  w[2].store(n, kRel);
  for (std::size_t i = 0; i < kSimTruthMaxJoints; ++i) {
    const bool used = i < n;
    w[kPos + i].store(std::bit_cast<std::uint64_t>(used ? s.position[i] : 0.0), kRel);
    w[kVel + i].store(std::bit_cast<std::uint64_t>(used ? s.velocity[i] : 0.0), kRel);
  }
  file_->seq.store(++seq_, std::memory_order_release);  // even: done
  ++published_;
}

// ---- reader --------------------------------------------------------------------------------

SimTruthReader::SimTruthReader(SimTruthReader&& o) noexcept : file_(o.file_) {
  o.file_ = nullptr;
}

SimTruthReader& SimTruthReader::operator=(SimTruthReader&& o) noexcept {
  if (this != &o) {
    close();
    file_ = o.file_;
    o.file_ = nullptr;
  }
  return *this;
}

SimTruthReader::~SimTruthReader() {
  close();
}

void SimTruthReader::close() noexcept {
  if (file_ != nullptr) unmap(file_);
  file_ = nullptr;
}

bool SimTruthReader::open(const std::string& path, std::string& error) {
  close();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) {
      error = quoted(path);
      error.append(" does not exist (is sonoservo-ctl running with --sim-truth ")
          .append(path)
          .append("?)");
    } else {
      error = sys_error(path, "cannot open it");
    }
    return false;
  }
  auto fail = [&](std::string text) {
    error = std::move(text);
    ::close(fd);
    return false;
  };
  struct stat st {};
  if (::fstat(fd, &st) != 0) return fail(sys_error(path, "cannot stat it"));
  if (!S_ISREG(st.st_mode)) return fail(quoted(path) + " is not a regular file");
  const auto bytes = static_cast<std::uint64_t>(st.st_size);
  struct {
    std::uint64_t magic;
    std::uint32_t version;
    std::uint32_t size;
  } head{};
  if (bytes < sizeof head) {
    std::string s = quoted(path);
    s.append(" is ")
        .append(std::to_string(bytes))
        .append(" bytes: too short to be a sonoservo sim-truth file");
    return fail(std::move(s));
  }
  if (::pread(fd, &head, sizeof head, 0) != static_cast<ssize_t>(sizeof head))
    return fail(sys_error(path, "cannot read its header"));
  if (head.magic != kSimTruthMagic)
    return fail(quoted(path) +
                " is not a sonoservo sim-truth file (it does not start with "
                "\"SSVTRUTH\")");
  if (head.version != kSimTruthVersion) {
    std::string s = quoted(path);
    s.append(" has layout version ")
        .append(std::to_string(head.version))
        .append("; this build reads version ")
        .append(std::to_string(kSimTruthVersion))
        .append(" (controller and simulator from different builds?)");
    return fail(std::move(s));
  }
  if (bytes != kSimTruthFileBytes || head.size != kSimTruthFileBytes) {
    std::string s = quoted(path);
    s.append(" is ")
        .append(std::to_string(bytes))
        .append(" bytes and its header says ")
        .append(std::to_string(head.size))
        .append("; a version-")
        .append(std::to_string(kSimTruthVersion))
        .append(" sim-truth file is ")
        .append(std::to_string(kSimTruthFileBytes))
        .append(" bytes");
    return fail(std::move(s));
  }
  void* m = ::mmap(nullptr, kSimTruthFileBytes, PROT_READ, MAP_SHARED, fd, 0);
  if (m == MAP_FAILED) return fail(sys_error(path, "cannot map it"));
  ::close(fd);
  file_ = static_cast<const SimTruthFile*>(m);
  return true;
}

std::uint32_t SimTruthReader::board_id() const {
  return file_ != nullptr ? file_->board_id : 0;
}

bool SimTruthReader::writer_closed() const {
  return file_ != nullptr && file_->closed.load(std::memory_order_acquire) != 0;
}

bool SimTruthReader::read(SimTruthSample& out, int max_retries) const {
  if (file_ == nullptr) return false;
  std::array<std::uint64_t, kSimTruthWords> w{};
  for (int attempt = 0; attempt <= std::max(max_retries, 0); ++attempt) {
    const std::uint64_t s1 = file_->seq.load(std::memory_order_acquire);
    if (s1 == 0) return false;     // nothing published yet
    if ((s1 & 1U) != 0) continue;  // a write in progress
    // Acquire loads: the second sequence load cannot move before them (see publish()).
    for (std::size_t i = 0; i < kSimTruthWords; ++i)
      w[i] = file_->word[i].load(std::memory_order_acquire);
    if (file_->seq.load(std::memory_order_relaxed) != s1) continue;  // torn: overwritten
    out.time_ns = std::bit_cast<std::int64_t>(w[0]);
    out.cycle = w[1];
    out.n_joints = static_cast<std::uint32_t>(std::min<std::uint64_t>(w[2], kSimTruthMaxJoints));
    for (std::size_t i = 0; i < kSimTruthMaxJoints; ++i) {
      out.position[i] = std::bit_cast<double>(w[kPos + i]);
      out.velocity[i] = std::bit_cast<double>(w[kVel + i]);
    }
    return true;
  }
  return false;
}

}  // namespace sonoservo::protocol_io
