// The simulation-truth seqlock file (protocol_io/sim_truth.hpp): round trip, consistency under a
// fast writer in another thread, refusals of wrong files with a sentence, and the real
// sonoservo-ctl publishing its simulated plant to another process.
#include "sonoservo/protocol_io/sim_truth.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <thread>
#include <vector>

#include "sonoservo/protocol_io/keyfile.hpp"
#include "test_random.hpp"

extern char** environ;  // NOLINT: POSIX

namespace sonoservo::protocol_io {
namespace {

namespace fs = std::filesystem;

class SimTruth : public ::testing::Test {
 protected:
  void SetUp() override {
    // A tmpfs where there is one, as the controller's users are told to use.
    const std::string base = fs::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
    std::string tmpl = base + "/sonoservo-truth-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir = tmpl;
  }
  void TearDown() override { fs::remove_all(dir); }
  [[nodiscard]] std::string path(const char* name) const { return (dir / name).string(); }
  fs::path dir;
};

/// Sample k: every field derived from k, so a torn read shows as a mismatch.
SimTruthSample sample_of(std::uint64_t k) {
  SimTruthSample s;
  s.time_ns = static_cast<std::int64_t>(k) * 1000 + 7;
  s.cycle = k;
  s.n_joints = static_cast<std::uint32_t>(1 + k % kSimTruthMaxJoints);
  for (std::size_t j = 0; j < s.n_joints; ++j) {
    s.position[j] = static_cast<double>(k) + 0.25 * static_cast<double>(j);
    s.velocity[j] = -static_cast<double>(k) - static_cast<double>(j);
  }
  return s;
}

/// Empty when `s` is sample_of(s.cycle), else what differs.
std::string inconsistency(const SimTruthSample& s) {
  const SimTruthSample e = sample_of(s.cycle);
  if (s.time_ns != e.time_ns) return "time_ns";
  if (s.n_joints != e.n_joints) return "n_joints";
  for (std::size_t j = 0; j < kSimTruthMaxJoints; ++j) {
    if (s.position[j] != e.position[j]) return "position " + std::to_string(j);
    if (s.velocity[j] != e.velocity[j]) return "velocity " + std::to_string(j);
  }
  return {};
}

TEST_F(SimTruth, RoundTripAndNothingBeforeTheFirstPublish) {
  std::string err;
  SimTruthWriter w;
  ASSERT_TRUE(w.open(path("truth"), 42, err)) << err;
  EXPECT_TRUE(w.on_tmpfs() || !fs::is_directory("/dev/shm"));
  EXPECT_EQ(fs::file_size(path("truth")), kSimTruthFileBytes);
  SimTruthReader r;
  ASSERT_TRUE(r.open(path("truth"), err)) << err;
  EXPECT_EQ(r.board_id(), 42U);
  SimTruthSample got;
  EXPECT_FALSE(r.read(got)) << "nothing published yet";

  SimTruthSample s;
  s.time_ns = -5;  // any bits survive
  s.cycle = 123456789012345ULL;
  s.n_joints = 3;
  s.position = {0.5, -1e-300, 100.0};
  s.velocity = {1.0, 2.0, -3.0};
  w.publish(s);
  ASSERT_TRUE(r.read(got));
  EXPECT_EQ(got.time_ns, -5);
  EXPECT_EQ(got.cycle, s.cycle);
  EXPECT_EQ(got.n_joints, 3U);
  for (std::size_t j = 0; j < kSimTruthMaxJoints; ++j) {
    EXPECT_EQ(got.position[j], s.position[j]) << j;
    EXPECT_EQ(got.velocity[j], s.velocity[j]) << j;
  }
  EXPECT_EQ(w.published(), 1U);

  // More joints than the file holds: clamped; unused joints read as zero.
  s.n_joints = 20;
  s.position.fill(9.0);
  w.publish(s);
  ASSERT_TRUE(r.read(got));
  EXPECT_EQ(got.n_joints, kSimTruthMaxJoints);
  s.n_joints = 1;
  w.publish(s);
  ASSERT_TRUE(r.read(got));
  EXPECT_EQ(got.position[0], 9.0);
  EXPECT_EQ(got.position[1], 0.0);
  EXPECT_FALSE(r.writer_closed());
}

TEST_F(SimTruth, WriterRemovesItsFileAndReaderKeepsTheLastSample) {
  std::string err;
  SimTruthReader r;
  {
    SimTruthWriter w;
    ASSERT_TRUE(w.open(path("truth"), 1, err)) << err;
    ASSERT_TRUE(r.open(path("truth"), err)) << err;
    w.publish(sample_of(77));
  }
  EXPECT_FALSE(fs::exists(path("truth")));
  EXPECT_TRUE(r.writer_closed());
  SimTruthSample got;
  ASSERT_TRUE(r.read(got));
  EXPECT_EQ(got.cycle, 77U);
  EXPECT_EQ(inconsistency(got), "");
}

TEST_F(SimTruth, ReopenReplacesTheFileAndAnOldReaderStaysValid) {
  std::string err;
  std::optional<SimTruthWriter> w1(std::in_place);
  ASSERT_TRUE(w1->open(path("truth"), 1, err)) << err;
  w1->publish(sample_of(5));
  SimTruthReader old_reader;
  ASSERT_TRUE(old_reader.open(path("truth"), err)) << err;
  SimTruthWriter w2;  // a restarted controller
  ASSERT_TRUE(w2.open(path("truth"), 2, err)) << err;
  SimTruthReader fresh;
  ASSERT_TRUE(fresh.open(path("truth"), err)) << err;
  EXPECT_EQ(fresh.board_id(), 2U);
  SimTruthSample got;
  EXPECT_FALSE(fresh.read(got));
  ASSERT_TRUE(old_reader.read(got));
  EXPECT_EQ(got.cycle, 5U);
  // Only a file still its own is removed: w1's destructor leaves w2's in place.
  w1.reset();
  EXPECT_TRUE(fs::exists(path("truth")));
}

TEST_F(SimTruth, ReaderInAnotherThreadSeesOnlyConsistentSamples) {
  constexpr std::uint64_t kSamples = 1'000'000;
  constexpr long kMaxReads = 50'000'000;  // bound on the reader loop whatever the scheduling
  std::string err;
  SimTruthWriter w;
  ASSERT_TRUE(w.open(path("truth"), 1, err)) << err;
  SimTruthReader r;
  ASSERT_TRUE(r.open(path("truth"), err)) << err;
  std::atomic<bool> done{false};
  long ok_reads = 0;
  long failed_reads = 0;
  long bad = 0;
  long backwards = 0;
  std::string first_bad;
  std::thread reader([&] {
    std::uint64_t last = 0;
    SimTruthSample s;
    for (long i = 0; i < kMaxReads && !done.load(std::memory_order_acquire); ++i) {
      if (!r.read(s, 4)) {
        ++failed_reads;
        continue;
      }
      ++ok_reads;
      const std::string why = inconsistency(s);
      if (!why.empty()) {
        if (bad++ == 0) first_bad = why;
      }
      if (s.cycle < last) ++backwards;
      last = s.cycle;
    }
  });
  for (std::uint64_t k = 1; k <= kSamples; ++k) w.publish(sample_of(k));
  done.store(true, std::memory_order_release);
  reader.join();
  std::printf("reads: %ld returned a sample, %ld gave up (none yet or torn 5 times)\n", ok_reads,
              failed_reads);
  EXPECT_EQ(bad, 0) << "first inconsistent field: " << first_bad;
  EXPECT_EQ(backwards, 0);
  SimTruthSample last;
  ASSERT_TRUE(r.read(last));
  EXPECT_EQ(last.cycle, kSamples);
  EXPECT_EQ(inconsistency(last), "");
}

TEST_F(SimTruth, MissingFileIsRefusedWithASentence) {
  SimTruthReader r;
  std::string err;
  EXPECT_FALSE(r.open(path("nope"), err));
  EXPECT_NE(err.find("does not exist"), std::string::npos) << err;
  EXPECT_NE(err.find("nope"), std::string::npos) << err;
  EXPECT_FALSE(r.is_open());
  SimTruthSample s;
  EXPECT_FALSE(r.read(s));
}

TEST_F(SimTruth, WriterNamesAFolderThatIsNotThere) {
  SimTruthWriter w;
  std::string err;
  EXPECT_FALSE(w.open(path("no-such-dir/truth"), 1, err));
  EXPECT_NE(err.find("no-such-dir/truth"), std::string::npos) << err;
  EXPECT_NE(err.find("folder"), std::string::npos) << err;
  EXPECT_FALSE(w.is_open());
  w.publish(sample_of(1));  // harmless when not open
}

TEST_F(SimTruth, WrongFilesAreRefusedWithASentence) {
  std::string err;
  // A good file to corrupt: copied while its writer holds it.
  {
    SimTruthWriter w;
    ASSERT_TRUE(w.open(path("good"), 1, err)) << err;
    w.publish(sample_of(3));
    fs::copy_file(path("good"), path("copy"));
  }
  std::ifstream in(path("copy"), std::ios::binary);
  const std::vector<char> good((std::istreambuf_iterator<char>(in)), {});
  ASSERT_EQ(good.size(), kSimTruthFileBytes);
  auto write = [&](const char* name, std::vector<char> bytes) {
    std::ofstream(path(name), std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path(name);
  };
  auto refused = [&](const std::string& p, const char* text) {
    SimTruthReader r;
    std::string e;
    EXPECT_FALSE(r.open(p, e)) << p;
    EXPECT_NE(e.find(text), std::string::npos) << e;
    EXPECT_NE(e.find(p), std::string::npos) << e;
    EXPECT_FALSE(r.is_open());
  };
  {
    SimTruthReader r;
    ASSERT_TRUE(r.open(write("ok", good), err)) << err;  // the copy itself is fine
    SimTruthSample s;
    ASSERT_TRUE(r.read(s));
    EXPECT_EQ(s.cycle, 3U);
  }
  refused(write("empty", {}), "too short");
  refused(write("text", std::vector<char>{'h', 'e', 'l', 'l', 'o', '\n'}), "too short");
  std::vector<char> b = good;
  b[0] = 'X';
  refused(write("magic", b), "not a sonoservo sim-truth file");
  refused(write("zeros", std::vector<char>(kSimTruthFileBytes, 0)), "not a sonoservo sim-truth");
  b = good;
  const std::uint32_t v = 99;
  std::memcpy(&b[8], &v, sizeof v);
  refused(write("version", b), "version 99");
  b = good;
  b.resize(kSimTruthFileBytes + 64);
  refused(write("long", b), "is 320 bytes");
  b = good;
  b.resize(kSimTruthFileBytes - 1);
  refused(write("short", b), "is 255 bytes");
  b = good;
  const std::uint32_t size = 512;
  std::memcpy(&b[12], &size, sizeof size);
  refused(write("header-size", b), "header says 512");
  refused(dir.string(), "not a regular file");
}

// ---- the real controller ---------------------------------------------------------------------

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// sonoservo-ctl with `args`, stdout and stderr to `log`; -1 when it could not be started.
pid_t spawn_ctl(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> all{SONOSERVO_CTL_BIN};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  argv.reserve(all.size() + 1);
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

/// Exit status of `pid` within `limit`, or -1 (then killed) when it did not exit.
int wait_exit(pid_t pid, std::chrono::milliseconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (std::chrono::steady_clock::now() < until) {
    if (::waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

std::string sim3() {
  std::string p = SONOSERVO_BOARDS_DIR;
  return p.append("/sim3.yaml");
}

std::string read_text(const std::string& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), {}};
}

class SimTruthCtl : public SimTruth {
 protected:
  void SetUp() override {
    SimTruth::SetUp();
    std::string err;
    ASSERT_TRUE(write_key_file(path("key"), test::test_key(), false, err)) << err;
  }
};

TEST_F(SimTruthCtl, ControllerPublishesThePlantAtHome) {
  const std::string truth = path("truth");
  const pid_t pid =
      spawn_ctl({"--key", path("key"), "--board", sim3(), "--bus", "sim", "--listen", "127.0.0.1:0",
                 "--port-file", path("port"), "--sim-truth", truth, "--duration", "20"},
                path("log"));
  ASSERT_GT(pid, 0);
  // Wait (bounded) for the first published sample.
  SimTruthReader r;
  SimTruthSample a;
  bool got = false;
  std::string err;
  for (int i = 0; i < 1000 && !got; ++i) {  // ≤ 10 s
    if (r.is_open() || r.open(truth, err)) got = r.read(a);
    if (!got) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!got) {
    ::kill(pid, SIGTERM);
    wait_exit(pid, std::chrono::seconds(10));
    FAIL() << "no sample: " << err << "\n" << read_text(path("log"));
  }
  EXPECT_EQ(r.board_id(), 1U);  // sim3's id
  SimTruthSample b = a;
  for (int i = 0; i < 500 && b.cycle < a.cycle + 20; ++i) {  // ≤ 5 s
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_TRUE(r.read(b));
  }
  EXPECT_GE(b.cycle, a.cycle + 20);
  EXPECT_GT(b.time_ns, a.time_ns);
  // Same clock as ours (CLOCK_MONOTONIC): a sanity bound, not a timing check.
  EXPECT_LT(std::abs(b.time_ns - monotonic_ns()), std::int64_t{60'000'000'000});
  // sim3 starts at rest at its home pose [0, 0, 100] mm and nothing commands it.
  ASSERT_EQ(b.n_joints, 3U);
  const std::array<double, 3> home{0.0, 0.0, 100.0};
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_NEAR(b.position[j], home[j], 1e-9) << j;
    EXPECT_NEAR(b.velocity[j], 0.0, 1e-9) << j;
  }
  EXPECT_FALSE(r.writer_closed());
  ::kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit(pid, std::chrono::seconds(10)), 0) << read_text(path("log"));
  EXPECT_TRUE(r.writer_closed());
  EXPECT_FALSE(fs::exists(truth)) << "the controller removes its file at exit";
}

TEST_F(SimTruthCtl, RefusedWithoutTheSimulatedBus) {
  for (const char* bus : {"modbus", "canopen"}) {
    const pid_t pid = spawn_ctl({"--key", path("key"), "--board", sim3(), "--bus", bus, "--listen",
                                 "127.0.0.1:0", "--sim-truth", path("truth"), "--duration", "5"},
                                path("log"));
    ASSERT_GT(pid, 0);
    EXPECT_EQ(wait_exit(pid, std::chrono::seconds(20)), 2) << bus;
    const std::string log = read_text(path("log"));
    EXPECT_NE(log.find("--sim-truth needs the simulated joints"), std::string::npos)
        << bus << ": " << log;
    EXPECT_FALSE(fs::exists(path("truth")));
  }
}

TEST_F(SimTruthCtl, UncreatableFileIsNamed) {
  const std::string truth = path("no-such-dir/truth");
  const pid_t pid = spawn_ctl({"--key", path("key"), "--board", sim3(), "--listen", "127.0.0.1:0",
                               "--sim-truth", truth, "--duration", "5"},
                              path("log"));
  ASSERT_GT(pid, 0);
  EXPECT_EQ(wait_exit(pid, std::chrono::seconds(20)), 1);
  const std::string log = read_text(path("log"));
  EXPECT_NE(log.find("--sim-truth"), std::string::npos) << log;
  EXPECT_NE(log.find(truth), std::string::npos) << log;
}

}  // namespace
}  // namespace sonoservo::protocol_io
